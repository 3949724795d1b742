/// \file
/// Gravity acting in the plane of motion (a vertical-plane arm), to the same first order in
/// the deflections as B: the potential U(q) = -Re[conj(g) P(q)] of the arm's first moment
///   P(q) = sum_k e^{i Theta_k} (c_k0 + sum_d c_kd delta_d)   (inertia_terms.hpp),
/// its gradient g(q) = dU/dq, which joins eq. (25) as B qdd + h + K q + D qd + g(q) = Q u, and
/// its Hessian dg/dq (the gravitational stiffness of a linearisation). Theta_k = theta_1 + ... +
/// theta_k. All functions are noexcept and allocation-free for fixed sizes; with zero gravity
/// they return zeros. The nonlinear model's potential is that of its exact positions
/// (nonlinear_dynamics.hpp).
#pragma once

#include <Eigen/Core>
#include <complex>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/nonlinear_dynamics.hpp"

namespace flexlink {

namespace detail {

/// e^{i Theta_k} and the first moment of each term row, z_k = e^{i Theta_k} (c_k . (1, delta)).
template <class ArmT>
struct FirstMomentTerms {
  using Complex = std::complex<double>;
  using LinkComplex = Eigen::Matrix<Complex, ArmT::Traits::links, 1>;
  LinkComplex frame, moment, suffix;  // suffix_j = sum_{k >= j} moment_k

  /// Sized for `arm`: compute() then allocates nothing (a workspace's terms).
  explicit FirstMomentTerms(const ArmT& arm) {
    frame.resize(arm.links());
    moment.resize(arm.links());
    suffix.resize(arm.links());
  }
  /// The terms at q.
  template <class DerivedQ>
  FirstMomentTerms(const ArmT& arm,
                   const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize)
      : FirstMomentTerms(arm) {
    compute(arm, q);
  }
  template <class DerivedQ>
  void compute(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
    const int n = arm.links(), M = arm.coordinates() - n;
    const auto& table = arm.firstMomentTable();
    eigen_assert(frame.size() == n);
    Complex e(1.0, 0.0);
    for (int k = 0; k < n; ++k) {
      e *= std::polar(1.0, static_cast<double>(q(k)));
      frame(k) = e;
      Complex c = table(k, 0);
      for (int d = 0; d < M; ++d) c += table(k, 1 + d) * static_cast<double>(q(n + d));
      moment(k) = e * c;
    }
    Complex running(0.0, 0.0);
    for (int k = n - 1; k >= 0; --k) suffix(k) = running += moment(k);
  }
};

}  // namespace detail

/// First moment integral of p dm over the whole arm (links, hubs, payload) [kg m], eq. (2)
/// to first order; divide by the total mass for the centre of mass.
template <class ArmT, class DerivedQ>
Eigen::Vector2d firstMoment(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(
    ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates());
  if (arm.usesRecursion()) {
    const std::complex<double> P = detail::nonlinearFirstMoment(arm, q);
    return {P.real(), P.imag()};
  }
  const detail::FirstMomentTerms<ArmT> terms(arm, q);
  const std::complex<double> P = terms.suffix(0);
  return {P.real(), P.imag()};
}

/// Gravitational potential U(q) = -g . P(q) [J] (zero for the horizontal arm).
template <class ArmT, class DerivedQ>
double gravitationalEnergy(const ArmT& arm,
                           const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates());
  if (!arm.hasGravity()) return 0.0;
  if (arm.usesRecursion()) {
    return -std::real(std::conj(arm.gravity()) * detail::nonlinearFirstMoment(arm, q));
  }
  const detail::FirstMomentTerms<ArmT> terms(arm, q);
  return -std::real(std::conj(arm.gravity()) * terms.suffix(0));
}

namespace detail {
/// g(q) of the first-order model from its first-moment terms at q (g sized N).
template <class ArmT, class DerivedG>
void firstOrderGravity(const ArmT& arm, const FirstMomentTerms<ArmT>& terms,
                       Eigen::MatrixBase<DerivedG>& g) noexcept {
  const int n = arm.links(), N = arm.coordinates();
  const std::complex<double> I(0.0, 1.0), conjG = std::conj(arm.gravity());
  const auto& table = arm.firstMomentTable();
  for (int j = 0; j < n; ++j) g(j) = -std::real(conjG * I * terms.suffix(j));  // dP/dtheta_j
  for (int d = 0; d < N - n; ++d) {
    std::complex<double> dP(0.0, 0.0);
    for (int k = 0; k < n; ++k) dP += terms.frame(k) * table(k, 1 + d);
    g(n + d) = -std::real(conjG * dP);
  }
}
}  // namespace detail

/// Generalised gravity forces g(q) = dU/dq (N entries), the term added to eq. (25).
template <class ArmT, class DerivedQ, class DerivedG>
void generalizedGravity(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                        Eigen::MatrixBase<DerivedG>& g) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates());
  g.derived().setZero(arm.coordinates());
  if (!arm.hasGravity()) return;
  if (arm.usesRecursion()) {
    detail::nonlinearGravity(arm, q, g);
    return;
  }
  const detail::FirstMomentTerms<ArmT> terms(arm, q);
  detail::firstOrderGravity(arm, terms, g);
}

/// g(q), returned by value.
template <class ArmT, class DerivedQ>
typename ArmT::Vector generalizedGravity(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize) {
  typename ArmT::Vector g(arm.coordinates());
  generalizedGravity(arm, q, g);
  return g;
}

namespace detail {
/// dTauDq += dg/dq of the first-order model (the closed form of gravityStiffness) with the
/// first-moment terms at q.
template <class ArmT>
void addFirstOrderGravityStiffness(const ArmT& arm, const FirstMomentTerms<ArmT>& terms,
                                   typename ArmT::Matrix& dTauDq) noexcept {
  const int n = arm.links(), N = arm.coordinates();
  const std::complex<double> I(0.0, 1.0), conjG = std::conj(arm.gravity());
  const auto& table = arm.firstMomentTable();
  for (int j = 0; j < n; ++j) {
    for (int l = j; l < n; ++l) {
      const double value = std::real(conjG * terms.suffix(l));
      dTauDq(j, l) += value;
      if (l != j) dTauDq(l, j) += value;
    }
  }
  for (int d = 0; d < N - n; ++d) {
    std::complex<double> running(0.0, 0.0);  // sum_{k >= j} e^{i Theta_k} c_k,d
    for (int j = n - 1; j >= 0; --j) {
      running += terms.frame(j) * table(j, 1 + d);
      const double value = -std::real(conjG * I * running);
      dTauDq(j, n + d) += value;
      dTauDq(n + d, j) += value;
    }
  }
}
}  // namespace detail

/// Gravitational stiffness dg/dq = d^2 U / dq^2 (N x N, symmetric; for the first-order model
/// zero between deflections, since U is linear in them). Nonlinear model: fourth-order central
/// differences of the exact g(q) with step 1e-3 (truncation and rounding both near 1e-12
/// relative), symmetrised.
template <class ArmT, class DerivedQ>
typename ArmT::Matrix gravityStiffness(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates());
  const int N = arm.coordinates();
  typename ArmT::Matrix H = ArmT::Matrix::Zero(N, N);
  if (!arm.hasGravity()) return H;
  if (arm.usesRecursion()) {
    constexpr double step = 1e-3;
    typename ArmT::Vector x = q, g1(N), g2(N), g3(N), g4(N);
    for (int k = 0; k < N; ++k) {
      x(k) = q(k) + step;
      detail::nonlinearGravity(arm, x, g1);
      x(k) = q(k) - step;
      detail::nonlinearGravity(arm, x, g2);
      x(k) = q(k) + 2.0 * step;
      detail::nonlinearGravity(arm, x, g3);
      x(k) = q(k) - 2.0 * step;
      detail::nonlinearGravity(arm, x, g4);
      x(k) = q(k);
      H.col(k) = (8.0 * (g1 - g2) - (g3 - g4)) / (12.0 * step);
    }
    const typename ArmT::Matrix Hs = 0.5 * (H + H.transpose());
    return Hs;
  }
  detail::addFirstOrderGravityStiffness(arm, detail::FirstMomentTerms<ArmT>(arm, q), H);
  return H;
}

}  // namespace flexlink
