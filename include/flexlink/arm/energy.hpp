/// \file
/// Kinetic (eq. 8), elastic (eq. 13) and total energy; conserved by the free undamped arm.
#pragma once

#include <Eigen/Core>

#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/inertia.hpp"

namespace flexlink {

/// Kinetic energy 1/2 qd^T B(q) qd (eq. 8, to first order in the deflections in B).
template <class ArmT, class DerivedQ, class DerivedV>
double kineticEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                     const Eigen::MatrixBase<DerivedV>& qd) noexcept(ArmT::Traits::fixedSize) {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  const typename ArmT::Vector momentum = B * qd;  // named: GCC 12 misreads the temporary
  return 0.5 * qd.dot(momentum);
}

/// Elastic energy 1/2 q^T K q (eq. 13 with eq. 35).
template <class ArmT, class DerivedQ>
double elasticEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  return 0.5 * q.dot(arm.stiffness().cwiseProduct(q));
}

/// Total energy E = 1/2 qd^T B qd + 1/2 q^T K q + U_g(q), conserved by the free undamped model.
template <class ArmT, class DerivedQ, class DerivedV>
double totalEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                   const Eigen::MatrixBase<DerivedV>& qd) noexcept(ArmT::Traits::fixedSize) {
  return kineticEnergy(arm, q, qd) + elasticEnergy(arm, q) + gravitationalEnergy(arm, q);
}

}  // namespace flexlink
