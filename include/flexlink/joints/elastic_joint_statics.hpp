/// \file
/// Statics of an ElasticJointArm (elastic_joint_arm.hpp): the arm held at given link angles,
/// and the stiffness of its static forces. At rest the motors' friction vanishes and the joint
/// torques tau = k (theta_m / r - theta) carry the link model's holding torques, so
///   K q + g(q) = Q tau,   u = tau / r
/// (Spong 1987: the motor angles theta_m = r (theta + tau / k) of a held posture).
#pragma once

#include <Eigen/Core>

#include "flexlink/arm/statics.hpp"
#include "flexlink/joints/elastic_joint_arm.hpp"

namespace flexlink {

namespace detail {
/// Adds, for coefficients c_i of 1/2 c (theta_m / r - theta)^2 (stiffness or damping), their
/// Hessian to S.
template <class LinkArm, class Coefficients, class Matrix>
void addJointCoupling(const ElasticJointArm<LinkArm>& arm, const Coefficients& c, Matrix& S) {
  const int N = arm.linkCoordinates();
  for (int i = 0; i < arm.links(); ++i) {
    const double r = arm.gearRatio()(i);
    S(i, i) += c(i);
    S(i, N + i) -= c(i) / r;
    S(N + i, i) -= c(i) / r;
    S(N + i, N + i) += c(i) / (r * r);
  }
}
}  // namespace detail

/// Stiffness of the static forces at x: the link model's K + dg/dq, and each joint spring's
/// Hessian of 1/2 k (theta_m / r - theta)^2 on (theta_i, theta_m,i).
template <class LinkArm, class DerivedX>
typename ElasticJointArm<LinkArm>::Matrix staticStiffness(const ElasticJointArm<LinkArm>& arm,
                                                          const Eigen::MatrixBase<DerivedX>& x) {
  arm.checkCoordinates(x);
  const int n = arm.links(), N = arm.linkCoordinates();
  typename ElasticJointArm<LinkArm>::Matrix S =
      ElasticJointArm<LinkArm>::Matrix::Zero(N + n, N + n);
  S.topLeftCorner(N, N) = staticStiffness(arm.linkArm(), x.head(N));
  detail::addJointCoupling(arm, arm.jointStiffness(), S);
  return S;
}

/// The arm held at link angles theta (n entries): the link model's holding equilibrium
/// (deflections and joint torques tau, statics.hpp), the motor angles theta_m = r (theta +
/// tau / k) that load the springs with tau, and the motor torques u = tau / r.
template <class LinkArm, class DerivedT>
StaticEquilibrium<ElasticJointArm<LinkArm>> holdingEquilibrium(
    const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedT>& theta,
    const NewtonOptions& options = {}) {
  const int n = arm.links(), N = arm.linkCoordinates();
  const StaticEquilibrium<LinkArm> links = holdingEquilibrium(arm.linkArm(), theta, options);
  StaticEquilibrium<ElasticJointArm<LinkArm>> eq;
  eq.q.resize(N + n);
  eq.q.head(N) = links.q;
  eq.q.tail(n) =
      arm.gearRatio().cwiseProduct(links.q.head(n) + links.u.cwiseQuotient(arm.jointStiffness()));
  eq.u = links.u.cwiseQuotient(arm.gearRatio());
  eq.iterations = links.iterations;
  eq.residual = links.residual;
  return eq;
}

}  // namespace flexlink
