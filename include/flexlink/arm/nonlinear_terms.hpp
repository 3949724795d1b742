/// \file
/// Setup-time modal tensors of the nonlinear model (docs/models.md): the moments of a link's
/// axial foreshortening u(x) = -1/2 delta^T G(x) delta, G_jk(x) = integral_0^x phi_j' phi_k' ds,
/// against the line density, so that the kinetic energy of the inextensible link is integrated
/// exactly in the deflections (no truncation) with a fixed set of numbers per link.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <vector>

#include "flexlink/arm/parameters.hpp"
#include "flexlink/beam/mode_set.hpp"
#include "flexlink/core/gauss_legendre.hpp"
#include "flexlink/core/setup_linkage.hpp"

namespace flexlink {

/// Integrals over one link of the nonlinear model (rho the line density, m_i modes):
///   mass, first, second = integral(rho (1, x, x^2));  phi1 = integral(rho phi),
///   phix = integral(rho x phi),  mphi = integral(rho phi phi^T)   (as the first-order model);
///   gbar = integral(rho G),  gx = integral(rho x G),  gtip = G(l);
///   t3[a][b][c] = integral(rho phi_a G_bc),  t4[a][b][c][d] = integral(rho G_ab G_cd).
struct NonlinearLinkTerms {
  int modes = 0;
  int offset = 0;  ///< index of delta_i1 in q
  double length = 0.0, mass = 0.0, first = 0.0, second = 0.0;
  Eigen::VectorXd phi1, phix, tipValue, tipSlope;
  Eigen::MatrixXd mphi, gbar, gx, gtip;
  std::vector<double> t3, t4;  ///< row-major, m^3 and m^4 entries

  double tensor3(int a, int b, int c) const noexcept {
    return t3[static_cast<std::size_t>((a * modes + b) * modes + c)];
  }
  double tensor4(int a, int b, int c, int d) const noexcept {
    return t4[static_cast<std::size_t>(((a * modes + b) * modes + c) * modes + d)];
  }
};

namespace detail {

/// Adds integral_a^b f(x) dx by 20-point Gauss-Legendre, f(x, weight) accumulating.
template <class F>
void gauss20(double a, double b, F&& f) {
  const GaussLegendre20& rule = GaussLegendre20::rule();
  const double centre = 0.5 * (a + b), half = 0.5 * (b - a);
  for (std::size_t i = 0; i < rule.abscissa.size(); ++i) {
    const double x = half * rule.abscissa[i], w = half * rule.weight[i];
    f(centre + x, w);
    f(centre - x, w);
  }
}

}  // namespace detail

/// The tensors of NonlinearLinkTerms for link `link` with mode set `set` (nullptr: rigid link).
/// G(x) at every node of the outer rule is integrated panel by panel (prefix sums over whole
/// panels plus one 20-point rule on the last partial panel), with as many panels as the mode
/// set uses for its own integrals.
FLEXLINK_SETUP_INLINE NonlinearLinkTerms nonlinearLinkTerms(const LinkParameters& link, int offset,
                                                            const DynamicModeSet* set)
#if FLEXLINK_SETUP_DEFINITIONS
{
  NonlinearLinkTerms t;
  const double l = link.length, rho = link.density;
  const int m = set ? set->count() : 0;
  t.modes = m;
  t.offset = offset;
  t.length = l;
  t.mass = rho * l;
  t.first = 0.5 * rho * l * l;
  t.second = rho * l * l * l / 3.0;
  t.phi1 = Eigen::VectorXd::Zero(m);
  t.phix = Eigen::VectorXd::Zero(m);
  t.tipValue = Eigen::VectorXd::Zero(m);
  t.tipSlope = Eigen::VectorXd::Zero(m);
  t.mphi = t.gbar = t.gx = t.gtip = Eigen::MatrixXd::Zero(m, m);
  t.t3.assign(static_cast<std::size_t>(m * m * m), 0.0);
  t.t4.assign(static_cast<std::size_t>(m * m * m * m), 0.0);
  if (m == 0) return t;
  t.phi1 = set->v();
  t.phix = set->w();
  t.mphi = 0.5 * (set->z() + set->z().transpose());  // symmetric to the last bit
  t.tipValue = set->tipValue();
  t.tipSlope = set->tipSlope();

  const double sMax = set->beta()(m - 1) * l;
  const int panels = std::max(8, static_cast<int>(std::ceil(sMax)) + 4);
  const double h = l / panels;
  Eigen::VectorXd slope(m);
  const auto slopeAt = [&](double x) {
    for (int j = 0; j < m; ++j) slope(j) = set->shape(j).derivative(1, x);
  };
  const auto addSlopeProduct = [&](Eigen::MatrixXd& G, double x, double w) {
    slopeAt(x);
    G.noalias() += w * slope * slope.transpose();
  };
  std::vector<Eigen::MatrixXd> prefix(static_cast<std::size_t>(panels) + 1,
                                      Eigen::MatrixXd::Zero(m, m));
  for (int p = 0; p < panels; ++p) {
    Eigen::MatrixXd G = prefix[static_cast<std::size_t>(p)];
    detail::gauss20(p * h, (p + 1) * h, [&](double x, double w) { addSlopeProduct(G, x, w); });
    prefix[static_cast<std::size_t>(p) + 1] = G;
  }
  t.gtip = prefix[static_cast<std::size_t>(panels)];

  Eigen::MatrixXd G(m, m);
  for (int p = 0; p < panels; ++p) {
    detail::gauss20(p * h, (p + 1) * h, [&](double x, double w) {
      G = prefix[static_cast<std::size_t>(p)];
      detail::gauss20(p * h, x, [&](double s, double ws) { addSlopeProduct(G, s, ws); });
      const double rw = rho * w;
      t.gbar += rw * G;
      t.gx += rw * x * G;
      for (int a = 0; a < m; ++a) {
        const double phiA = set->shape(a).value(x);
        for (int b = 0; b < m; ++b) {
          for (int c = 0; c < m; ++c) {
            t.t3[static_cast<std::size_t>((a * m + b) * m + c)] += rw * phiA * G(b, c);
            for (int d = 0; d < m; ++d) {
              t.t4[static_cast<std::size_t>(((a * m + b) * m + c) * m + d)] +=
                  rw * G(a, b) * G(c, d);
            }
          }
        }
      }
    });
  }
  return t;
}
#else
    ;
#endif

}  // namespace flexlink
