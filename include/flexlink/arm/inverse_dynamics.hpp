/// \file
/// Inverse dynamics: the generalised forces tau = B qdd + h + K q + D qd + g of eq. (25).
#pragma once

#include <Eigen/Core>

#include "flexlink/arm/arm_data.hpp"
#include "flexlink/arm/coriolis.hpp"
#include "flexlink/arm/elastic_forces.hpp"
#include "flexlink/arm/gravity.hpp"

namespace flexlink {

/// Inverse dynamics: the generalised forces tau = B qdd + h + K q + D qd + g (N entries). The arm
/// follows (q, qd, qdd) under joint torques u = tau_{1..n} only if tau_{n+1..N} = 0.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
typename ArmT::Vector inverseDynamics(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
    const Eigen::MatrixBase<DerivedA>& qdd) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates() &&
               qdd.size() == arm.coordinates());
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  typename ArmT::Vector h(arm.coordinates());
  detail::inertiaAndBias(arm, q, qd, B, h);
  typename ArmT::Vector tau = B * qdd + h + elasticAndDampingForces(arm, q, qd);
  if (arm.hasGravity()) {
    typename ArmT::Vector g(arm.coordinates());
    generalizedGravity(arm, q, g);
    tau += g;
  }
  return tau;
}

/// Inverse dynamics into data.tau by the data's plan (createData<Plan>(arm)), leaving B(q) and
/// h + g in `data`; allocates nothing.
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedA>
const typename ArmT::Vector& inverseDynamics(const ArmT& arm, ArmData<ArmT, Plan>& data,
                                             const Eigen::MatrixBase<DerivedQ>& q,
                                             const Eigen::MatrixBase<DerivedV>& qd,
                                             const Eigen::MatrixBase<DerivedA>& qdd) noexcept {
  eigen_assert(qdd.size() == arm.coordinates());
  detail::planTermsInto<true, true>(arm, data, q, qd);
  data.tau.noalias() = data.B * qdd;
  data.tau += data.h + arm.stiffness().cwiseProduct(q) + arm.dampingDiagonal().cwiseProduct(qd);
  return data.tau;
}

}  // namespace flexlink
