/// \file
/// Inverse dynamics of an ElasticJointArm and the derivatives of its forward dynamics. The
/// equations of motion (elastic_joint_dynamics.hpp) as generalised forces at (x, x', x''):
///   links:  tau_links(q, q', q'') + A^T J (A q'' + c theta_m'') - Q tau
///   motors: J (c A q'' + theta_m'') + tau / r + f(theta_m')
/// with tau_links = B q'' + h + K q + D q' + g the link model's inverse dynamics: the arm moves
/// so under the motor torques u exactly where the links' part is zero and the motors' is u.
/// Forward dynamics x'' = M^-1 (G(x, x', u)) then has the derivatives
///   dx''/dx = -M^-1 dF/dx,  dx''/dx' = -M^-1 dF/dx',  dx''/du = M^-1 [0; I]
/// with F the forces above at the x'' of forward dynamics (the derivatives of tau_links from
/// the link model's inverseDynamicsDerivatives, those of the springs, dampers and friction in
/// closed form).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "flexlink/arm/derivatives.hpp"
#include "flexlink/arm/inverse_dynamics.hpp"
#include "flexlink/joints/elastic_joint_dynamics.hpp"
#include "flexlink/joints/elastic_joint_statics.hpp"

namespace flexlink {

/// The generalised forces of the equations above at (x, xd, xdd): zero on the links' rows and
/// the motor torques on the motors' rows where (x, xd, xdd) is a motion of the arm.
template <class LinkArm, class DerivedX, class DerivedV, class DerivedA>
typename ElasticJointArm<LinkArm>::Vector inverseDynamics(const ElasticJointArm<LinkArm>& arm,
                                                          const Eigen::MatrixBase<DerivedX>& x,
                                                          const Eigen::MatrixBase<DerivedV>& xd,
                                                          const Eigen::MatrixBase<DerivedA>& xdd) {
  arm.checkCoordinates(x), arm.checkCoordinates(xd, "xd"), arm.checkCoordinates(xdd, "xdd");
  const int n = arm.links(), N = arm.linkCoordinates();
  const auto& A = arm.carrier();
  const auto J = arm.motorInertia().array();
  const typename LinkArm::JointVector tau = jointTorques(arm, x, xd);
  const double c = arm.couplingFactor();
  // each rotor's angular momentum rate J (a_i^T q'' + theta_m,i'') in the complete model, and
  // the parts of it that each row sees
  const typename LinkArm::JointVector carried = A * xdd.head(N);
  typename ElasticJointArm<LinkArm>::Vector F(N + n);
  F.head(N) = inverseDynamics(arm.linkArm(), x.head(N), xd.head(N), xdd.head(N));
  F.head(N).noalias() +=
      A.transpose() * (J * (carried.array() + c * xdd.segment(N, n).array())).matrix();
  F.head(n) -= tau;
  F.tail(n) = (J * (c * carried.array() + xdd.segment(N, n).array()) +
               tau.array() / arm.gearRatio().array())
                  .matrix() +
              motorFriction(arm, xd);
  return F;
}

/// The derivatives of the forces of inverseDynamics at (x, xd, xdd): dF/dx and dF/dxd (dF/dxdd
/// is inertia(arm, x)).
template <class LinkArm, class DerivedX, class DerivedV, class DerivedA>
void inverseDynamicsDerivatives(const ElasticJointArm<LinkArm>& arm,
                                const Eigen::MatrixBase<DerivedX>& x,
                                const Eigen::MatrixBase<DerivedV>& xd,
                                const Eigen::MatrixBase<DerivedA>& xdd,
                                typename ElasticJointArm<LinkArm>::Matrix& dFdx,
                                typename ElasticJointArm<LinkArm>::Matrix& dFdxd) {
  const int n = arm.links(), N = arm.linkCoordinates();
  typename LinkArm::Matrix dq(N, N), dqd(N, N);
  inverseDynamicsDerivatives(arm.linkArm(), x.head(N), xd.head(N), xdd.head(N), dq, dqd);
  dFdx.setZero(N + n, N + n);
  dFdxd.setZero(N + n, N + n);
  dFdx.topLeftCorner(N, N) = dq;
  dFdxd.topLeftCorner(N, N) = dqd;
  detail::addJointCoupling(arm, arm.jointStiffness(), dFdx);
  detail::addJointCoupling(arm, arm.jointDamping(), dFdxd);
  // friction: viscous + coulomb / smoothing sech^2(w / smoothing)
  for (int i = 0; i < n; ++i) {
    const double s = arm.frictionSmoothing()(i), c = std::cosh(xd(N + i) / s);
    dFdxd(N + i, N + i) += arm.frictionViscous()(i) + arm.frictionCoulomb()(i) / (s * c * c);
  }
}

/// x'' and its derivatives in x, xd and the motor torques u at (x, xd, u); false (x'' NaN) if
/// the link model's B(q) is not positive definite.
template <class LinkArm, class DerivedX, class DerivedV, class DerivedU>
bool forwardDynamicsDerivatives(const ElasticJointArm<LinkArm>& arm,
                                const Eigen::MatrixBase<DerivedX>& x,
                                const Eigen::MatrixBase<DerivedV>& xd,
                                const Eigen::MatrixBase<DerivedU>& u,
                                ForwardDynamicsDerivatives<ElasticJointArm<LinkArm>>& out) {
  using ArmT = ElasticJointArm<LinkArm>;
  const int n = arm.links(), size = arm.coordinates();
  out.qdd = forwardDynamics(arm, x, xd, u);
  if (!out.qdd.allFinite()) {
    out.dqddDq.setConstant(size, size, std::nan(""));
    out.dqddDqd.setConstant(size, size, std::nan(""));
    out.dqddDu.setConstant(size, n, std::nan(""));
    return false;
  }
  typename ArmT::Matrix dFdx(size, size), dFdxd(size, size);
  inverseDynamicsDerivatives(arm, x, xd, out.qdd, dFdx, dFdxd);
  const Eigen::LLT<typename ArmT::Matrix> M(inertia(arm, x));
  out.dqddDq = -M.solve(dFdx);
  out.dqddDqd = -M.solve(dFdxd);
  typename ArmT::InputMatrix inputs = ArmT::InputMatrix::Zero(size, n);
  inputs.bottomRows(n).setIdentity();
  out.dqddDu = M.solve(inputs);
  return true;
}

}  // namespace flexlink
