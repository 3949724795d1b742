/// \file
/// The inertia matrix B(q) (eqs. 8-11, 32) by value or into a matrix, and its positive
/// definiteness.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/plan_terms.hpp"

namespace flexlink {

/// Inertia matrix B(q) (eqs. 8-11, 32) into `B` (N x N, symmetric, full), by the arm's
/// automatic plan (evaluation_plan.hpp; ArmData's inertia(arm, data, q) takes any plan).
template <class ArmT, class DerivedQ, class DerivedB>
void inertia(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
             Eigen::MatrixBase<DerivedB>& B) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates());
  typename ArmT::Vector unused;  // not written: no bias requested
  detail::planTerms<plan::Automatic, true, false>(arm, q, q, B, unused);
}

/// Inertia matrix B(q) (eq. 32), returned by value.
template <class ArmT, class DerivedQ>
typename ArmT::Matrix inertia(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(
    ArmT::Traits::fixedSize) {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  return B;
}

/// B(q) into data.B by the data's plan (createData<Plan>(arm)); allocates nothing.
template <class ArmT, class Plan, class DerivedQ>
const typename ArmT::Matrix& inertia(const ArmT& arm, ArmData<ArmT, Plan>& data,
                                     const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  detail::planTermsInto<true, false>(arm, data, q, q);
  return data.B;
}

/// True if B(q) is positive definite (its Cholesky factorisation succeeds); noexcept and
/// allocation-free for fixed sizes. The first-order model's B loses definiteness once the
/// deflections are large (docs/models.md); the nonlinear model's is definite by construction.
template <class ArmT, class DerivedQ>
bool inertiaPositiveDefinite(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(
    ArmT::Traits::fixedSize) {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  if (!B.allFinite()) return false;
  const Eigen::LLT<typename ArmT::Matrix> llt(B);
  return llt.info() == Eigen::Success;
}

}  // namespace flexlink
