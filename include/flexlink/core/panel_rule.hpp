/// \file
/// The quadrature of the geometrically exact model along a link: composite 8-point
/// Gauss-Legendre on equal panels, with the panel's integration matrix S, S_kj =
/// integral_0^{t_k} l_j(t) dt (l_j the Lagrange polynomials through the nodes t_j on [0, 1]),
/// so that the running integral F(x_k) = integral_0^{x_k} f of a smooth f is sum_j S_kj f(x_j)
/// (spectral integration: exact for polynomials of degree 7 on each panel).
#pragma once

#include <array>

#include "flexlink/core/gauss_legendre.hpp"

namespace flexlink {

/// Nodes, weights and integration matrix of one panel, on [0, 1] (nodes ascending).
struct PanelRule {
  static constexpr int nodes = 8;
  std::array<double, nodes> node{}, weight{};
  std::array<std::array<double, nodes>, nodes> running{};  ///< S_kj

  static const PanelRule& rule() {
    static const PanelRule computed = compute();
    return computed;
  }

  /// The Lagrange polynomial l_j through the nodes, at t.
  double lagrange(int j, double t) const noexcept {
    double p = 1.0;
    for (int k = 0; k < nodes; ++k) {
      if (k != j) p *= (t - node[k]) / (node[j] - node[k]);
    }
    return p;
  }

 private:
  static PanelRule compute() {
    PanelRule r;
    const auto& g = GaussLegendre<nodes>::rule();
    constexpr int half = nodes / 2;
    for (int i = 0; i < half; ++i) {  // [-1, 1] -> [0, 1], ascending
      r.node[half - 1 - i] = 0.5 * (1.0 - g.abscissa[i]);
      r.node[half + i] = 0.5 * (1.0 + g.abscissa[i]);
      r.weight[half - 1 - i] = r.weight[half + i] = 0.5 * g.weight[i];
    }
    // integral_0^{t_k} l_j = t_k sum_q w_q l_j(t_k t_q): the rule is exact for degree 7
    for (int k = 0; k < nodes; ++k) {
      for (int j = 0; j < nodes; ++j) {
        double s = 0.0;
        for (int q = 0; q < nodes; ++q) s += r.weight[q] * r.lagrange(j, r.node[k] * r.node[q]);
        r.running[k][j] = r.node[k] * s;
      }
    }
    return r;
  }
};

}  // namespace flexlink
