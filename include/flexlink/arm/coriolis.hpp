/// \file
/// Velocity terms of eq. (25): h(q, qd) = C(q, qd) qd (the Christoffel formula, eq. 26) by the
/// arm's automatic plan (evaluation_plan.hpp), the Coriolis matrix C and Bdot.
#pragma once

#include <Eigen/Core>
#include <type_traits>

#include "flexlink/arm/inertia.hpp"
#include "flexlink/arm/inertia_basis.hpp"
#include "flexlink/arm/nonlinear_dynamics.hpp"
#include "flexlink/arm/plan_terms.hpp"
#include "flexlink/arm/table_dynamics.hpp"

namespace flexlink {

namespace detail {

/// C(q, qd) of the nonlinear model by polarisation of h, which is a quadratic form in qd:
/// h(qd) = Gamma(qd, qd) with Gamma_ijk the Christoffel symbols of B, so
/// C e_j = Gamma(e_j, qd) = (h(qd + e_j) - h(qd - e_j)) / 4, exactly (2N evaluations of h), into
/// C on the recursion's workspace `w` and the vectors v, plus, minus (allocates nothing).
template <class ArmT, class DerivedQ, class DerivedV>
void nonlinearCoriolisInto(const ArmT& arm, NonlinearWorkspace<ArmT>& w,
                           const Eigen::MatrixBase<DerivedQ>& q,
                           const Eigen::MatrixBase<DerivedV>& qd, typename ArmT::Vector& v,
                           typename ArmT::Vector& plus, typename ArmT::Vector& minus,
                           typename ArmT::Matrix& C) noexcept {
  const int N = arm.coordinates();
  eigen_assert(C.rows() == N && C.cols() == N && plus.size() == N && minus.size() == N);
  typename ArmT::Matrix unused;  // (not written: no inertia requested)
  v = qd;
  for (int j = 0; j < N; ++j) {
    v(j) = qd(j) + 1.0;
    nonlinearTerms<false, true>(arm, w, q, v, {}, unused, plus);
    v(j) = qd(j) - 1.0;
    nonlinearTerms<false, true>(arm, w, q, v, {}, unused, minus);
    v(j) = qd(j);
    C.col(j) = 0.25 * (plus - minus);
  }
}

/// The same on storage of its own (which allocates for run-time sizes).
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix nonlinearCoriolis(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
    const Eigen::MatrixBase<DerivedV>& qd) noexcept(ArmT::Traits::fixedSize) {
  const int N = arm.coordinates();
  NonlinearWorkspace<ArmT> w(arm);
  typename ArmT::Vector v(N), plus(N), minus(N);
  typename ArmT::Matrix C(N, N);
  nonlinearCoriolisInto(arm, w, q, qd, v, plus, minus, C);
  return C;
}

/// C(q, qd) of a first-order arm by its generated kernel (GeneratedKernel::coriolis) into C
/// (N x N); false, C untouched, for an arm that does not evaluate by one.
template <class ArmT, class DerivedQ, class DerivedV>
bool kernelCoriolis(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                    const Eigen::MatrixBase<DerivedV>& qd, typename ArmT::Matrix& C) noexcept {
  if constexpr (ArmT::Kernel::available || !ArmT::Traits::fixedSize) {
    if (!arm.usesGeneratedKernel()) return false;
    visitKernel(arm, [&](auto* kernel, const double* k) {
      using K = std::remove_pointer_t<decltype(kernel)>;
      eigen_assert(C.rows() == K::coordinates && C.cols() == K::coordinates);
      double trig[K::trigSize];
      K::angles(q, trig);
      Eigen::Map<Eigen::Matrix<double, K::coordinates, K::coordinates>> fixedC(C.data());
      K::coriolis(k, trig, q, qd, fixedC);
    });
    return true;
  } else {
    static_cast<void>(arm);
    static_cast<void>(q);
    static_cast<void>(qd);
    static_cast<void>(C);
    return false;
  }
}

}  // namespace detail

/// h(q, qd): Coriolis and centrifugal terms by the Christoffel formula (26).
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Vector bias(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
    const Eigen::MatrixBase<DerivedV>& qd) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  typename ArmT::Vector h(arm.coordinates());
  typename ArmT::Matrix unused;  // not written: no inertia requested
  detail::planTerms<plan::Automatic, false, true>(arm, q, qd, unused, h);
  return h;
}

/// h(q, qd) + g(q) into data.h by the data's plan (Pinocchio's nonLinearEffects: the velocity
/// terms and gravity; bias() without gravity); allocates nothing.
template <class ArmT, class Plan, class DerivedQ, class DerivedV>
const typename ArmT::Vector& nonlinearEffects(const ArmT& arm, ArmData<ArmT, Plan>& data,
                                              const Eigen::MatrixBase<DerivedQ>& q,
                                              const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  detail::planTermsInto<false, true>(arm, data, q, qd);
  return data.h;
}

/// Coriolis matrix of the Christoffel symbols, C_ij = sum_k Gamma_ijk qd_k: C qd = h and
/// Bdot - 2 C is skew-symmetric. First-order model: C = (Bdot + X - X^T) / 2 with
/// X = d(B qd)/dq, by the generated kernel where the arm has one, else from one pass over the
/// table: each entry of B gathers its terms' rows of d f / d(q, t) (detail::basisJacobian), so
/// d B_ab / dq_l and Bdot_ab come out together. Nonlinear model: by polarisation of h.
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix coriolisMatrix(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
    const Eigen::MatrixBase<DerivedV>& qd) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  if (arm.usesRecursion()) return detail::nonlinearCoriolis(arm, q, qd);
  const int N = arm.coordinates();
  typename ArmT::Matrix C(N, N);
  if (detail::kernelCoriolis(arm, q, qd, C)) return C;
  using Row =
      Eigen::Matrix<double, 1,
                    ArmT::Traits::coordinates == Eigen::Dynamic ? Eigen::Dynamic
                                                                : ArmT::Traits::coordinates + 1>;
  const InertiaTable& table = arm.inertiaTable();
  const detail::InertiaBasis<ArmT> basis(arm, q);
  detail::BasisJacobian<ArmT> G;
  detail::basisJacobian(arm, basis, q, qd, G);
  typename ArmT::Matrix X = ArmT::Matrix::Zero(N, N);
  C.setZero();
  const int* index = table.basisIndex.data();
  const double* coefficient = table.coefficient.data();
  for (int e = 0; e < table.entries(); ++e) {
    const int a = table.entryRow[static_cast<std::size_t>(e)],
              b = table.entryCol[static_cast<std::size_t>(e)];
    Row dB = Row::Zero(N + 1);  // d B_ab / dq_l, l < N, and Bdot_ab
    for (int t = table.entryStart[static_cast<std::size_t>(e)];
         t < table.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
      dB.noalias() += coefficient[t] * G.row(index[t]);
    }
    X.row(a).noalias() += qd(b) * dB.head(N);
    C(a, b) = dB(N);
    if (a != b) {
      X.row(b).noalias() += qd(a) * dB.head(N);
      C(b, a) = dB(N);
    }
  }
  C += X - X.transpose();
  C *= 0.5;
  return C;
}

/// dB/dt along qd (nonlinear model: C + C^T).
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix inertiaRate(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
    const Eigen::MatrixBase<DerivedV>& qd) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  if (arm.usesRecursion()) {
    const typename ArmT::Matrix C = detail::nonlinearCoriolis(arm, q, qd);
    typename ArmT::Matrix Bdot = C + C.transpose();
    return Bdot;
  }
  typename ArmT::Matrix Bdot(arm.coordinates(), arm.coordinates());
  const detail::InertiaBasis<ArmT> basis(arm, q);
  detail::VelocityScratch<ArmT> scratch(arm);
  typename ArmT::Vector unused;
  detail::tableVelocityTerms<false, true>(arm, basis, q, qd, scratch, unused, Bdot);
  return Bdot;
}

namespace detail {

/// B(q) and h(q, qd) with the trigonometry of one call shared.
template <class ArmT, class DerivedQ, class DerivedV>
void inertiaAndBias(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                    const Eigen::MatrixBase<DerivedV>& qd, typename ArmT::Matrix& B,
                    typename ArmT::Vector& h) noexcept(ArmT::Traits::fixedSize) {
  planTerms<plan::Automatic, true, true>(arm, q, qd, B, h);
}

}  // namespace detail

}  // namespace flexlink
