/// \file
/// One link of the geometrically exact model (docs/models.md): an inextensible, unshearable
/// planar rod described by its rotation field psi(x) = phi'(x)^T delta in its base frame, whose
/// points sit at w(x) = integral_0^x e^{i psi(s)} ds. The integrals of the kinetic energy along
/// the link are not closed-form in delta: they are evaluated by the panel rule of
/// core/panel_rule.hpp, with the panel count chosen at setup (exactLinkTerms).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "flexlink/arm/parameters.hpp"
#include "flexlink/beam/mode_set.hpp"
#include "flexlink/core/exception.hpp"
#include "flexlink/core/panel_rule.hpp"
#include "flexlink/core/planar.hpp"
#include "flexlink/core/setup_linkage.hpp"

namespace flexlink {

/// Setup-time constants of one link of the geometrically exact model.
struct ExactLinkTerms {
  static constexpr int nodesPerPanel = PanelRule::nodes;
  int modes = 0;
  int offset = 0;  ///< index of delta_i1 in q
  int panels = 0;
  double length = 0.0, density = 0.0, panelLength = 0.0;
  /// phi_j'(x_k) at the K = 8 panels nodes, row k (panel by panel, ascending x)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> slope;
  Eigen::VectorXd tipSlope;  ///< phi_j'(l)
  /// max relative change of the link's integrals when the panels are doubled, at the setup's
  /// test states (slopes up to 1.5 rad): the quadrature's error estimate
  double quadratureChange = 0.0;
};

/// Storage of exactLinkSums and its results, all in the link's base frame (mu = rho dx):
///   c = integral(mu w), second = integral(mu |w|^2), W_l = integral(mu dw/d delta_l),
///   v_l = integral(mu Re(conj(i w) dw/d delta_l)), M_lk = integral(mu Re(conj(dw_l) dw_k));
///   with a rate: F = integral(mu b), torque = integral(mu Re(conj(i w) b)),
///   f_l = integral(mu Re(conj(dw/d delta_l) b)), b = local - omega^2 w + 2 i omega wdot + wddot
///   the acceleration at qdd = 0; the tip w(l), dw(l)/d delta, wdot(l), wddot(l).
/// \tparam Modes the link's mode count if fixed; MaxModes a bound for run-time counts (no
/// allocation when fixed).
template <class Scalar, int Modes = Eigen::Dynamic, int MaxModes = Eigen::Dynamic>
struct ExactLinkScratch {
  static constexpr int Nodes = PanelRule::nodes;
  static constexpr int Max = Modes != Eigen::Dynamic ? Modes : MaxModes;
  using Vector = Eigen::Matrix<Scalar, Modes, 1, 0, Max, 1>;
  using Matrix = Eigen::Matrix<Scalar, Modes, Modes, 0, Max, Max>;
  using NodeModes = Eigen::Matrix<Scalar, Nodes, Modes, 0, Nodes, Max>;
  using C = Planar<Scalar>;

  Vector startX, startY, aX, aY;   // dw/d delta at the panel's start (the tip at the end), node
  Vector Wx, Wy, v, f;
  Matrix M;
  NodeModes Gx, Gy;  // i e^{i psi_j} phi_l'(x_j) at the panel's nodes
  C c, wTip, wTipRate, wTipAcceleration, F;
  Scalar second, torque;

  ExactLinkScratch() = default;
  explicit ExactLinkScratch(int m) { resize(m); }
  void resize(int m) {
    for (Vector* x : {&startX, &startY, &aX, &aY, &Wx, &Wy, &v, &f}) x->resize(m);
    M.resize(m, m);
    Gx.resize(Nodes, m);
    Gy.resize(Nodes, m);
  }
  /// dw(l)/d delta_l (after exactLinkSums)
  C tipDerivative(int l) const { return C(startX(l), startY(l)); }
};

/// The integrals of ExactLinkScratch for the link `L` at deflections d (m entries), rates dd
/// (read with WithBias), the base frame's angular rate omega and the acceleration of the base
/// point r_i in the base frame `local` (at qdd = 0). Scalar: double or a differentiation scalar
/// (d only); allocates nothing. Cost: 8 K (m + 3) products for the running integrals and K m^2
/// for M, K = 8 panels.
template <bool WithInertia, bool WithBias, class Scalar, int Modes, int MaxModes, class DerivedD,
          class DerivedDD>
void exactLinkSums(const ExactLinkTerms& L, ExactLinkScratch<Scalar, Modes, MaxModes>& s,
                   const Eigen::MatrixBase<DerivedD>& d, const Eigen::MatrixBase<DerivedDD>& dd,
                   double omega, const Planar<Scalar>& local) noexcept {
  using C = Planar<Scalar>;
  constexpr int Nodes = PanelRule::nodes;
  const PanelRule& rule = PanelRule::rule();
  const int m = Modes != Eigen::Dynamic ? Modes : L.modes;
  const double h = L.panelLength, rho = L.density, omega2 = omega * omega;
  const Scalar zero(0.0);
  C w(zero, zero), wd(zero, zero), wdd(zero, zero);
  for (int l = 0; l < m; ++l) s.startX(l) = s.startY(l) = zero;
  s.c = s.F = C(zero, zero);
  s.second = s.torque = zero;
  if constexpr (WithInertia) {
    for (int l = 0; l < m; ++l) {
      s.Wx(l) = s.Wy(l) = s.v(l) = zero;
      for (int k = 0; k < m; ++k) s.M(l, k) = zero;
    }
  }
  if constexpr (WithBias) {
    for (int l = 0; l < m; ++l) s.f(l) = zero;
  }
  std::array<C, Nodes> E, Ed, Edd;  // e^{i psi}, i e^{i psi} psidot, -e^{i psi} psidot^2
  for (int p = 0; p < L.panels; ++p) {
    for (int j = 0; j < Nodes; ++j) {
      const double* phi = L.slope.data() + static_cast<Eigen::Index>(p * Nodes + j) * m;
      Scalar psi = zero;
      for (int l = 0; l < m; ++l) psi += phi[l] * d(l);
      E[static_cast<std::size_t>(j)] = C::polar(psi);
      const C& e = E[static_cast<std::size_t>(j)];
      for (int l = 0; l < m; ++l) {
        s.Gx(j, l) = Scalar(-phi[l] * e.y);
        s.Gy(j, l) = Scalar(phi[l] * e.x);
      }
      if constexpr (WithBias) {
        double rate = 0.0;
        for (int l = 0; l < m; ++l) rate += phi[l] * dd(l);
        Ed[static_cast<std::size_t>(j)] = rate * e.turned();
        Edd[static_cast<std::size_t>(j)] = (-rate * rate) * e;
      }
    }
    for (int k = 0; k < Nodes; ++k) {
      const auto& S = rule.running[static_cast<std::size_t>(k)];
      C wk = w;
      for (int j = 0; j < Nodes; ++j) wk += (h * S[static_cast<std::size_t>(j)]) * E[static_cast<std::size_t>(j)];
      for (int l = 0; l < m; ++l) {
        Scalar x = s.startX(l), y = s.startY(l);
        for (int j = 0; j < Nodes; ++j) {
          const double hs = h * S[static_cast<std::size_t>(j)];
          x += hs * s.Gx(j, l);
          y += hs * s.Gy(j, l);
        }
        s.aX(l) = x;
        s.aY(l) = y;
      }
      const double mu = rho * h * rule.weight[static_cast<std::size_t>(k)];
      s.c += mu * wk;
      s.second += mu * (wk.x * wk.x + wk.y * wk.y);
      if constexpr (WithInertia) {
        for (int l = 0; l < m; ++l) {
          s.Wx(l) += mu * s.aX(l);
          s.Wy(l) += mu * s.aY(l);
          s.v(l) += mu * (wk.x * s.aY(l) - wk.y * s.aX(l));
          for (int r = 0; r <= l; ++r) s.M(r, l) += mu * (s.aX(r) * s.aX(l) + s.aY(r) * s.aY(l));
        }
      }
      if constexpr (WithBias) {
        C wdk = wd, wddk = wdd;
        for (int j = 0; j < Nodes; ++j) {
          const double hs = h * S[static_cast<std::size_t>(j)];
          wdk += hs * Ed[static_cast<std::size_t>(j)];
          wddk += hs * Edd[static_cast<std::size_t>(j)];
        }
        const C b = local - omega2 * wk + (2.0 * omega) * wdk.turned() + wddk;
        s.F += mu * b;
        s.torque += mu * (wk.x * b.y - wk.y * b.x);
        for (int l = 0; l < m; ++l) s.f(l) += mu * (s.aX(l) * b.x + s.aY(l) * b.y);
      }
    }
    for (int j = 0; j < Nodes; ++j) {
      const double hw = h * rule.weight[static_cast<std::size_t>(j)];
      w += hw * E[static_cast<std::size_t>(j)];
      for (int l = 0; l < m; ++l) {
        s.startX(l) += hw * s.Gx(j, l);
        s.startY(l) += hw * s.Gy(j, l);
      }
      if constexpr (WithBias) {
        wd += hw * Ed[static_cast<std::size_t>(j)];
        wdd += hw * Edd[static_cast<std::size_t>(j)];
      }
    }
  }
  if constexpr (WithInertia) {
    for (int l = 0; l < m; ++l) {
      for (int r = 0; r < l; ++r) s.M(l, r) = s.M(r, l);
    }
  }
  s.wTip = w;
  s.wTipRate = wd;
  s.wTipAcceleration = wdd;
}

/// The constants of link `link` (nullptr set: a rigid link, one panel, exact) with the panel
/// count chosen so that doubling it changes the link's integrals by at most 1e-13 relative at
/// test states with slopes up to 1.5 rad (ExactLinkTerms::quadratureChange), then multiplied by
/// `refinement`. Throws NumericalFailure if 256 panels do not reach that.
FLEXLINK_SETUP_INLINE ExactLinkTerms exactLinkTerms(const LinkParameters& link, int offset,
                                                    const DynamicModeSet* set, int refinement = 1)
#if FLEXLINK_SETUP_DEFINITIONS
{
  const int m = set ? set->count() : 0;
  const auto build = [&](int panels) {
    ExactLinkTerms t;
    t.modes = m;
    t.offset = offset;
    t.length = link.length;
    t.density = link.density;
    t.panels = panels;
    t.panelLength = link.length / panels;
    t.slope.resize(static_cast<Eigen::Index>(panels) * PanelRule::nodes, m);
    t.tipSlope = set ? Eigen::VectorXd(set->tipSlope()) : Eigen::VectorXd::Zero(0);
    for (int p = 0; p < panels; ++p) {
      for (int j = 0; j < PanelRule::nodes; ++j) {
        const double x = (p + PanelRule::rule().node[static_cast<std::size_t>(j)]) * t.panelLength;
        for (int l = 0; l < m; ++l) {
          t.slope(p * PanelRule::nodes + j, l) = set->shape(l).derivative(1, x);
        }
      }
    }
    return t;
  };
  if (m == 0) return build(refinement);
  // test states: two deflection patterns scaled to a largest slope of 1.5 rad, with rates
  const auto flatten = [&](const ExactLinkTerms& t, const Eigen::VectorXd& d,
                           const Eigen::VectorXd& dd) {
    ExactLinkScratch<double> s(m);
    exactLinkSums<true, true>(t, s, d, dd, 1.3, Planar<double>(0.4, -0.7));
    Eigen::VectorXd out(12 + 6 * m + m * m);
    int k = 0;
    for (const Planar<double>& z : {s.c, s.wTip, s.wTipRate, s.wTipAcceleration, s.F}) {
      out(k++) = z.x;
      out(k++) = z.y;
    }
    out(k++) = s.second;
    out(k++) = s.torque;
    for (int l = 0; l < m; ++l) {
      for (double x : {s.Wx(l), s.Wy(l), s.v(l), s.f(l), s.startX(l), s.startY(l)}) out(k++) = x;
      for (int r = 0; r < m; ++r) out(k++) = s.M(l, r);
    }
    return out;
  };
  const ExactLinkTerms fine = build(64);  // (only for the test states' scale)
  std::array<Eigen::VectorXd, 2> deflection;
  for (int pattern = 0; pattern < 2; ++pattern) {
    Eigen::VectorXd d(m);
    for (int l = 0; l < m; ++l) d(l) = (pattern == 0 ? 1.0 : (l % 2 ? -1.0 : 1.0)) / (1.0 + l);
    const double largest = (fine.slope * d).cwiseAbs().maxCoeff();
    deflection[static_cast<std::size_t>(pattern)] = d * (1.5 / largest);
  }
  const Eigen::VectorXd rate = Eigen::VectorXd::LinSpaced(m, 1.0, -0.5);
  const double sMax = set->beta()(m - 1) * link.length;
  int panels = std::max(1, static_cast<int>(std::ceil(sMax / 4.0)));
  for (; panels <= 256; panels *= 2) {
    const ExactLinkTerms t = build(panels), doubled = build(2 * panels);
    double change = 0.0;
    for (const Eigen::VectorXd& d : deflection) {
      const Eigen::VectorXd a = flatten(t, d, rate), b = flatten(doubled, d, rate);
      change = std::max(change, (a - b).cwiseAbs().maxCoeff() / b.cwiseAbs().maxCoeff());
    }
    if (change <= 1e-13) {
      ExactLinkTerms chosen = refinement == 1 ? t : build(refinement * panels);
      chosen.quadratureChange = change;
      return chosen;
    }
  }
  throw NumericalFailure("links: the geometrically exact model's quadrature of a link with " +
                         std::to_string(m) + " modes did not converge in 256 panels");
}
#else
    ;
#endif

}  // namespace flexlink
