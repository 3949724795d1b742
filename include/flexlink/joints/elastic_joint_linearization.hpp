/// \file
/// Linearisation of an ElasticJointArm about an equilibrium and its natural modes with the
/// motors free or clamped. The rotors add no velocity terms (their carrier matrix A is
/// constant, elastic_joint_arm.hpp) and the link model's h is quadratic in the rates, so about
/// a rest state exactly
///   A = [[0, I], [-M^-1 S, -M^-1 D]],   B_u = [[0], [M^-1 [0; I]]]
/// with M(x0) the mass matrix, S the static stiffness (elastic_joint_statics.hpp) and D the
/// links' damping, the joints' dampers and the motors' friction linearised at rest (viscous +
/// coulomb / smoothing).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "flexlink/arm/linearization.hpp"
#include "flexlink/joints/elastic_joint_dynamics.hpp"
#include "flexlink/joints/elastic_joint_statics.hpp"

namespace flexlink {

/// The damping of the linearised arm at rest (see above).
template <class LinkArm>
typename ElasticJointArm<LinkArm>::Matrix linearDamping(const ElasticJointArm<LinkArm>& arm) {
  const int n = arm.links(), N = arm.linkCoordinates();
  typename ElasticJointArm<LinkArm>::Matrix D =
      ElasticJointArm<LinkArm>::Matrix::Zero(N + n, N + n);
  D.topLeftCorner(N, N) = arm.linkArm().damping();
  detail::addJointCoupling(arm, arm.jointDamping(), D);
  D.diagonal().tail(n) +=
      arm.frictionViscous() + arm.frictionCoulomb().cwiseQuotient(arm.frictionSmoothing());
  return D;
}

/// Linearises about the rest state (x0, 0, u0); throws InvalidParameter if it is not an
/// equilibrium (holdingEquilibrium in elastic_joint_statics.hpp finds one under gravity).
template <class LinkArm, class DerivedX, class DerivedU>
Linearization<ElasticJointArm<LinkArm>> linearize(const ElasticJointArm<LinkArm>& arm,
                                                  const Eigen::MatrixBase<DerivedX>& x0,
                                                  const Eigen::MatrixBase<DerivedU>& u0) {
  using ArmT = ElasticJointArm<LinkArm>;
  arm.checkCoordinates(x0, "x0");
  detail::requireSize("u0", static_cast<long>(u0.size()), arm.links());
  const int n = arm.links(), N = arm.linkCoordinates(), size = N + n;
  const typename ArmT::Vector x(x0);
  const typename ArmT::Vector zero = ArmT::Vector::Zero(size);
  // at rest x'' = 0 exactly when x0 is an equilibrium under u0
  const typename ArmT::Vector xdd = forwardDynamics(arm, x, zero, u0);
  const typename ArmT::Matrix M = inertia(arm, x);
  const typename ArmT::Vector F = M * xdd;
  const double scale =
      std::max({(staticStiffness(arm, x) * x).cwiseAbs().maxCoeff(), u0.cwiseAbs().maxCoeff(),
                generalizedGravity(arm.linkArm(), x.head(N)).cwiseAbs().maxCoeff(), 1e-300});
  Eigen::Index worst = 0;
  if (!(F.cwiseAbs().maxCoeff(&worst) <= 1e-8 * scale)) {
    const int k = static_cast<int>(worst);
    throw InvalidParameter("x0[" + std::to_string(k) + "] = " + detail::formatValue(x(k)) +
                           " is not an equilibrium with u0: the force on " +
                           coordinateName(arm, k) + " is " + detail::formatValue(F(k)) +
                           " (holdingEquilibrium gives the motor angles of a held posture)");
  }
  const Eigen::LLT<typename ArmT::Matrix> llt(M);
  Linearization<ArmT> lin;
  lin.A.setZero(2 * size, 2 * size);
  lin.A.topRightCorner(size, size).setIdentity();
  lin.A.bottomLeftCorner(size, size) = -llt.solve(staticStiffness(arm, x));
  lin.A.bottomRightCorner(size, size) = -llt.solve(linearDamping(arm));
  typename ArmT::Matrix inputs = ArmT::Matrix::Zero(size, size);
  inputs.bottomRightCorner(n, n).setIdentity();
  lin.Bu.setZero(2 * size, n);
  lin.Bu.bottomRows(size) = llt.solve(inputs).rightCols(n);
  return lin;
}

/// Natural modes of the undamped arm at the equilibrium x0: (S) v = w^2 M(x0) v over all of x
/// (joints and motors free: without gravity the first n frequencies are the zero rigid-body
/// ones), or with `motorsClamped` over the link coordinates (theta_m held: the links swing on
/// the joint springs).
template <class LinkArm, class DerivedX>
ArmModes armModes(const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedX>& x0,
                  bool motorsClamped) {
  arm.checkCoordinates(x0, "x0");
  const int size = motorsClamped ? arm.linkCoordinates() : arm.coordinates();
  const Eigen::MatrixXd M = inertia(arm, x0), S = staticStiffness(arm, x0);
  return detail::generalizedModes(S.topLeftCorner(size, size), M.topLeftCorner(size, size));
}

}  // namespace flexlink
