/// \file
/// K q + D qd: the elastic and dissipative generalised forces of eq. (25).
#pragma once

#include <Eigen/Core>

namespace flexlink {

/// K q + D qd: the elastic and dissipative generalised forces.
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Vector elasticAndDampingForces(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
    const Eigen::MatrixBase<DerivedV>& qd) noexcept(ArmT::Traits::fixedSize) {
  typename ArmT::Vector f =
      arm.stiffness().cwiseProduct(q) + arm.dampingDiagonal().cwiseProduct(qd);
  return f;
}

}  // namespace flexlink
