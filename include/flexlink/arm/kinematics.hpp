/// \file
/// Direct and differential kinematics of the planar flexible arm (eqs. 1-7). First-order
/// model: the linearised end rotation E_i = I + y'_ie S; nonlinear model: E_i = e^{i y'_ie} and
/// the axial foreshortening u_i(x) = -1/2 integral_0^x y_i'^2 (nonlinear_dynamics.hpp);
/// geometrically exact model: E_i = e^{i psi_i(l_i)} and the points
/// w_i(x) = integral_0^x e^{i psi_i} (exact_dynamics.hpp). Planar
/// vectors are complex numbers here: A_i, E_i and S = i all commute, so
/// W_k = e^{i Theta_k} prod_{l<k} E_l.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <complex>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/nonlinear_dynamics.hpp"

namespace flexlink {

namespace detail {

/// The tip w_i(l_i) of link i in its base frame (geometrically exact model), and
/// dw_i(l_i)/d delta_ij in `derivative` (m entries) if not null.
template <class ArmT, class DerivedQ>
std::complex<double> exactLinkTip(const ArmT& arm, int link, const Eigen::MatrixBase<DerivedQ>& q,
                                  std::complex<double>* derivative = nullptr) noexcept {
  const ExactLinkTerms& L = arm.exactTerms(link);
  typename NonlinearWorkspace<ArmT>::ExactScratch s(L.modes);
  const Eigen::VectorXd none;
  exactLinkSums<false, false>(L, s, q.segment(L.offset, L.modes), none, 0.0, {0.0, 0.0});
  if (derivative) {
    for (int j = 0; j < L.modes; ++j) {
      derivative[j] = {s.tipDerivative(j).x, s.tipDerivative(j).y};
    }
  }
  return {s.wTip.x, s.wTip.y};
}

/// The point w_i(x) = integral_0^x e^{i psi_i} of link i in its base frame (geometrically exact
/// model), by the link's panel rule on [0, x] (the last panel shortened), and
/// dw_i(x)/d delta_ij = i integral_0^x e^{i psi_i} phi_ij' in `derivative` if not null.
template <class ArmT, class DerivedQ>
std::complex<double> exactLinkPoint(const ArmT& arm, int link, double x,
                                    const Eigen::MatrixBase<DerivedQ>& q,
                                    std::complex<double>* derivative = nullptr) noexcept {
  using Complex = std::complex<double>;
  const ExactLinkTerms& L = arm.exactTerms(link);
  const int m = L.modes;
  x = std::min(std::max(x, 0.0), L.length);
  if (x >= L.length) return exactLinkTip(arm, link, q, derivative);
  for (int j = 0; j < m; ++j) {
    if (derivative) derivative[j] = 0.0;
  }
  const PanelRule& rule = PanelRule::rule();
  Complex w(0.0, 0.0);
  for (double a = 0.0; a < x; a += L.panelLength) {
    const double h = std::min(L.panelLength, x - a);
    for (int k = 0; k < PanelRule::nodes; ++k) {
      const double s = a + h * rule.node[static_cast<std::size_t>(k)];
      const double weight = h * rule.weight[static_cast<std::size_t>(k)];
      double psi = 0.0;
      for (int j = 0; j < m; ++j) {
        psi += arm.modeSet(link).shape(j).derivative(1, s) * q(L.offset + j);
      }
      const Complex e = std::polar(1.0, psi);
      w += weight * e;
      if (derivative) {
        for (int j = 0; j < m; ++j) {
          derivative[j] +=
              weight * arm.modeSet(link).shape(j).derivative(1, s) * Complex(0.0, 1.0) * e;
        }
      }
    }
  }
  return w;
}

/// Frames W_k and joint positions r_k, k = 1..n+1 (index k-1), from q.
template <class ArmT, class DerivedQ>
struct ChainKinematics {
  using Complex = std::complex<double>;
  Eigen::Matrix<Complex, ArmT::Traits::jointPoints, 1> r;  // r_1..r_{n+1}
  Eigen::Matrix<Complex, ArmT::Traits::jointPoints, 1> W;  // W_1..W_n (last entry: W_n E_n)
  Eigen::Matrix<Complex, ArmT::Traits::jointPoints, 1> E;  // E_1..E_n

  ChainKinematics(const ArmT& arm,
                  const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize) {
    const int n = arm.links();
    r.resize(n + 1);
    W.resize(n + 1);
    E.resize(n + 1);
    Complex frame(1.0, 0.0);
    r(0) = 0.0;
    for (int i = 0; i < n; ++i) {
      frame *= std::polar(1.0, q(i));
      W(i) = frame;
      double y = 0.0, slope = 0.0;
      for (int j = 0; j < arm.modes(i); ++j) {
        const int k = arm.offset(i) + j;
        y += arm.tipValues()(k) * q(k);
        slope += arm.tipSlopes()(k) * q(k);
      }
      double axial = arm.link(i).length;
      if (arm.isGeometricallyExact()) {
        const Complex w = exactLinkTip(arm, i, q);
        axial = w.real();
        y = w.imag();
        E(i) = std::polar(1.0, slope);
      } else if (arm.isNonlinear()) {
        const NonlinearLinkTerms& L = arm.nonlinearTerms(i);
        for (int j = 0; j < L.modes; ++j) {
          for (int k = 0; k < L.modes; ++k) {
            axial -= 0.5 * q(L.offset + j) * L.gtip(j, k) * q(L.offset + k);
          }
        }
        E(i) = std::polar(1.0, slope);
      } else {
        E(i) = Complex(1.0, slope);
      }
      r(i + 1) = r(i) + frame * Complex(axial, y);
      frame *= E(i);
    }
    W(n) = frame;
  }
};

inline Eigen::Vector2d toVector(std::complex<double> z) noexcept { return {z.real(), z.imag()}; }

/// (G(x) delta_i)_j = integral_0^x phi_j' y_i' ds for link i (nonlinear model), by 20-point
/// Gauss-Legendre on panels as fine as the link's setup quadrature.
template <class ArmT, class DerivedQ, class DerivedOut>
void slopeMoments(const ArmT& arm, int link, double x, const Eigen::MatrixBase<DerivedQ>& q,
                  Eigen::MatrixBase<DerivedOut>& out) noexcept {
  const int m = arm.modes(link), o = arm.offset(link);
  out.derived().setZero(m);
  if (!arm.isFlexible(link) || x <= 0.0) return;
  const DynamicModeSet& set = arm.modeSet(link);
  const double l = arm.link(link).length;
  const double sMax = set.beta()(m - 1) * l;
  const int panels = std::max(
      1, static_cast<int>(std::ceil(std::max(8.0, std::ceil(sMax) + 4.0) * std::min(x, l) / l)));
  const double h = std::min(x, l) / panels;
  for (int p = 0; p < panels; ++p) {
    gauss20(p * h, (p + 1) * h, [&](double s, double w) {
      double slope = 0.0;
      for (int j = 0; j < m; ++j) slope += set.shape(j).derivative(1, s) * q(o + j);
      for (int j = 0; j < m; ++j) out(j) += w * set.shape(j).derivative(1, s) * slope;
    });
  }
}

/// Position of abscissa x of link i in its own frame: x + u_i(x) + i y_i(x) (u = 0 for the
/// first-order model).
template <class ArmT, class DerivedQ>
std::complex<double> linkPoint(const ArmT& arm, int link, double x,
                               const Eigen::MatrixBase<DerivedQ>& q) noexcept;

}  // namespace detail

/// Joint positions r_1 (= 0) .. r_n and the tip r_{n+1} as columns (eq. 2).
template <class ArmT, class DerivedQ>
typename ArmT::Traits::JointPositions jointPositions(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize) {
  const detail::ChainKinematics<ArmT, DerivedQ> chain(arm, q);
  typename ArmT::Traits::JointPositions out(2, arm.links() + 1);
  for (int k = 0; k <= arm.links(); ++k) out.col(k) = detail::toVector(chain.r(k));
  return out;
}

/// Tip position r_{n+1} (eq. 2).
template <class ArmT, class DerivedQ>
Eigen::Vector2d tipPosition(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(
    ArmT::Traits::fixedSize) {
  const detail::ChainKinematics<ArmT, DerivedQ> chain(arm, q);
  return detail::toVector(chain.r(arm.links()));
}

/// Tip orientation alpha_n + y'_ne = sum theta_i + sum y'_ie (eqs. 4, 11); the first-order
/// model's frames turn by this angle to first order, the nonlinear model's exactly.
template <class ArmT, class DerivedQ>
double tipOrientation(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  double alpha = q.head(arm.links()).sum();
  alpha += arm.tipSlopes().dot(q);
  return alpha;
}

/// Deflection y_i(x) of link i (0-based) at abscissa x (eq. 17): the point's displacement
/// normal to the link's base frame (geometrically exact model: Im w_i(x), no longer the sum of
/// the modes).
template <class ArmT, class DerivedQ>
double linkDeflection(const ArmT& arm, int link, double x,
                      const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  if (arm.isGeometricallyExact()) {
    return arm.isFlexible(link) ? detail::exactLinkPoint(arm, link, x, q).imag() : 0.0;
  }
  double y = 0.0;
  if (arm.isFlexible(link)) {
    const DynamicModeSet& set = arm.modeSet(link);
    for (int j = 0; j < arm.modes(link); ++j) y += set.shape(j).value(x) * q(arm.offset(link) + j);
  }
  return y;
}

/// Tip deflections y_i(l_i) of every link.
template <class ArmT, class DerivedQ>
typename ArmT::JointVector tipDeflections(const ArmT& arm,
                                          const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  typename ArmT::JointVector y(arm.links());
  for (int i = 0; i < arm.links(); ++i) {
    if (arm.isGeometricallyExact()) {
      y(i) = arm.isFlexible(i) ? detail::exactLinkTip(arm, i, q).imag() : 0.0;
      continue;
    }
    y(i) = arm.tipValues()
               .segment(arm.offset(i), arm.modes(i))
               .dot(q.segment(arm.offset(i), arm.modes(i)));
  }
  return y;
}

/// Absolute position p_i(x) of the point at abscissa x on link i (0-based) (eq. 2).
template <class ArmT, class DerivedQ>
Eigen::Vector2d pointPosition(
    const ArmT& arm, int link, double x,
    const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize) {
  const detail::ChainKinematics<ArmT, DerivedQ> chain(arm, q);
  const std::complex<double> p = chain.r(link) + chain.W(link) * detail::linkPoint(arm, link, x, q);
  return detail::toVector(p);
}

namespace detail {
template <class ArmT, class DerivedQ>
std::complex<double> linkPoint(const ArmT& arm, int link, double x,
                               const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  if (arm.isGeometricallyExact()) return exactLinkPoint(arm, link, x, q);
  double axial = x;
  if (arm.isNonlinear()) {
    typename NonlinearScratch<ArmT>::template Local<double> Gd;
    slopeMoments(arm, link, x, q, Gd);
    axial -= 0.5 * Gd.dot(q.segment(arm.offset(link), arm.modes(link)));
  }
  return {axial, linkDeflection(arm, link, x, q)};
}
}  // namespace detail

namespace detail {
/// The columns of d p / d q (2 x N) for a point p on link i (0-based), given its own-link terms
/// own(j) = d w_i / d delta_ij in link i's frame (w_i: the point in that frame):
///   theta_k (k <= i): S (p - r_k);  delta_kj (k < i): W_k S phi_kj,e + phi'_kj,e E_k^-1 S (p -
///   r_{k+1}); delta_ij: W_i own(j).  (Derivatives of eqs. 1-3 with E_k = I + y'_ke S.)
/// Nonlinear model: delta_kj (k < i): W_k (phi_kj,e i - (G_k(l_k) delta_k)_j) + phi'_kj,e S
/// (p - r_{k+1}).
template <class ArmT, class Chain, class DerivedQ, class DerivedJ, class Own>
void chainJacobian(const ArmT& arm, const Chain& chain, int link, std::complex<double> p,
                   const Eigen::MatrixBase<DerivedQ>& q, Eigen::MatrixBase<DerivedJ>& J,
                   Own&& own) noexcept {
  using Complex = std::complex<double>;
  const Complex I(0.0, 1.0);
  J.derived().setZero(2, arm.coordinates());
  for (int k = 0; k <= link; ++k) J.col(k) = toVector(I * (p - chain.r(k)));
  for (int k = 0; k < link; ++k) {
    if (arm.isGeometricallyExact()) {
      const ExactLinkTerms& L = arm.exactTerms(k);
      Eigen::Matrix<Complex, NonlinearScratch<ArmT>::Capacity, 1> tip(arm.coordinates());
      exactLinkTip(arm, k, q, tip.data());
      for (int j = 0; j < L.modes; ++j) {
        const Complex col = chain.W(k) * tip(j) + L.tipSlope(j) * I * (p - chain.r(k + 1));
        J.col(L.offset + j) = toVector(col);
      }
    } else if (arm.isNonlinear()) {
      const NonlinearLinkTerms& L = arm.nonlinearTerms(k);
      for (int j = 0; j < L.modes; ++j) {
        double gd = 0.0;  // (G_k(l_k) delta_k)_j
        for (int c = 0; c < L.modes; ++c) gd += L.gtip(j, c) * q(L.offset + c);
        const Complex col =
            chain.W(k) * Complex(-gd, L.tipValue(j)) + L.tipSlope(j) * I * (p - chain.r(k + 1));
        J.col(L.offset + j) = toVector(col);
      }
    } else {
      const Complex turn = I / chain.E(k) * (p - chain.r(k + 1)), offsetFrame = I * chain.W(k);
      for (int j = 0; j < arm.modes(k); ++j) {
        const int c = arm.offset(k) + j;
        J.col(c) = toVector(offsetFrame * arm.tipValues()(c) + arm.tipSlopes()(c) * turn);
      }
    }
  }
  for (int j = 0; j < arm.modes(link); ++j) {
    J.col(arm.offset(link) + j) = toVector(chain.W(link) * own(j));
  }
}
}  // namespace detail

/// Jacobian d p / d q (2 x N) of the point at abscissa x on link i (0-based); see
/// detail::chainJacobian for the columns.
template <class ArmT, class DerivedQ, class DerivedJ>
void pointJacobian(const ArmT& arm, int link, double x, const Eigen::MatrixBase<DerivedQ>& q,
                   Eigen::MatrixBase<DerivedJ>& J) noexcept(ArmT::Traits::fixedSize) {
  using Complex = std::complex<double>;
  const detail::ChainKinematics<ArmT, DerivedQ> chain(arm, q);
  const Complex p = chain.r(link) + chain.W(link) * detail::linkPoint(arm, link, x, q);
  typename detail::NonlinearScratch<ArmT>::template Local<double>
      Gd;  // (G_i(x) delta_i), nonlinear model
  Gd.setZero(arm.modes(link));
  if (arm.isNonlinear()) detail::slopeMoments(arm, link, x, q, Gd);
  Eigen::Matrix<Complex, detail::NonlinearScratch<ArmT>::Capacity, 1> own(arm.coordinates());
  if (arm.isGeometricallyExact() && arm.isFlexible(link)) {
    detail::exactLinkPoint(arm, link, x, q, own.data());
  }
  // (the column function is called for the link's modes only: never for a rigid link)
  detail::chainJacobian(arm, chain, link, p, q, J, [&](int j) {
    if (arm.isGeometricallyExact()) return own(j);
    return Complex(-Gd(j), arm.modeSet(link).shape(j).value(x));
  });
}

/// Tip Jacobian d r_{n+1} / d q (2 x N), the point x = l_n of the last link, from the tip
/// values of setup (no mode shape is evaluated).
template <class ArmT, class DerivedQ>
typename ArmT::Traits::TipJacobian tipJacobian(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize) {
  using Complex = std::complex<double>;
  typename ArmT::Traits::TipJacobian J(2, arm.coordinates());
  const detail::ChainKinematics<ArmT, DerivedQ> chain(arm, q);
  const int last = arm.links() - 1, o = arm.offset(last);
  Eigen::Matrix<Complex, detail::NonlinearScratch<ArmT>::Capacity, 1> own(arm.coordinates());
  if (arm.isGeometricallyExact()) detail::exactLinkTip(arm, last, q, own.data());
  detail::chainJacobian(arm, chain, last, chain.r(last + 1), q, J, [&](int j) {
    if (arm.isGeometricallyExact()) return own(j);
    double gd = 0.0;  // (G_n(l_n) delta_n)_j of the nonlinear model
    if (arm.isNonlinear()) {
      const NonlinearLinkTerms& L = arm.nonlinearTerms(last);
      for (int c = 0; c < L.modes; ++c) gd += L.gtip(j, c) * q(o + c);
    }
    return Complex(-gd, arm.tipValues()(o + j));
  });
  return J;
}

/// Tip velocity J(q) qd.
template <class ArmT, class DerivedQ, class DerivedV>
Eigen::Vector2d tipVelocity(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                            const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  return tipJacobian(arm, q) * qd;
}

}  // namespace flexlink
