/// \file
/// Dynamics of an ElasticJointArm (elastic_joint_arm.hpp). With J = diag(J_m), A the carrier
/// matrix, c the coupling factor (1 complete, 0 reduced), tau the joint torques and f the motor
/// friction, the equations of motion are
///   (B(q) + A^T J A) q'' + c A^T J theta_m'' = Q tau - h - K q - D q' - g      (links)
///   c J A q'' + J theta_m''                  = u - tau / r - f                 (motors)
/// with u the motor torques. Solved by eliminating theta_m'': complete, B q'' = F_q - A^T F_m
/// (one more solve with the link model's factorisation of B); reduced,
/// (B + A^T J A) q'' = F_q by the Woodbury identity on that factorisation (n more solves).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "flexlink/arm/energy.hpp"
#include "flexlink/arm/forward_dynamics.hpp"
#include "flexlink/arm/kinematics.hpp"
#include "flexlink/joints/elastic_joint_arm.hpp"

namespace flexlink {

/// The workspace of an ElasticJointArm's forward dynamics: the link model's, and the motors'.
template <class LinkArm, class Plan>
struct ArmData<ElasticJointArm<LinkArm>, Plan> {
  using ArmT = ElasticJointArm<LinkArm>;
  using Vector = typename ArmT::Vector;
  using LinkVector = typename ArmT::LinkVector;
  using JointVector = typename ArmT::JointVector;
  using EvaluationPlan = Plan;

  explicit ArmData(const ElasticJointArm<LinkArm>& arm)
      : links(arm.linkArm()),
        qdd(arm.coordinates()),
        tau(arm.links()),
        motorForce(arm.links()),
        correction(arm.linkCoordinates()),
        solved(arm.linkCoordinates(), arm.links()),
        capacitance(arm.links(), arm.links()),
        capacitanceFactor(arm.links()),
        projected(arm.links()) {}

  ArmData<LinkArm, Plan> links;  ///< the link model's: B(q), h + g, the factorisation of B
  Vector qdd;                    ///< the last forward dynamics result, (q'', theta_m'')
  JointVector tau;               ///< the joint torques of the last call
  JointVector motorForce;        ///< F_m = u - tau / r - f of the last call
  LinkVector correction;         ///< scratch
  using Capacitance = Eigen::Matrix<double, LinkArm::Traits::links, LinkArm::Traits::links>;
  /// the reduced model's Woodbury terms: B^-1 A^T, J^-1 + A B^-1 A^T and its factor, A q''_0
  Eigen::Matrix<double, LinkArm::Traits::coordinates, LinkArm::Traits::links> solved;
  Capacitance capacitance;
  Eigen::LLT<Capacitance> capacitanceFactor;
  JointVector projected;
};

namespace detail {
/// The link model's part q of x, and the motors' theta_m (fixed-size blocks for fixed sizes);
/// writable where x is.
template <class LinkArm, class X>
auto linkPart(const ElasticJointArm<LinkArm>& arm, X&& x) noexcept {
  constexpr int N = ElasticJointArm<LinkArm>::linkSize;
  if constexpr (N != Eigen::Dynamic) {
    (void)arm;
    return x.template head<N>();
  } else {
    return x.head(arm.linkCoordinates());
  }
}
template <class LinkArm, class X>
auto motorPart(const ElasticJointArm<LinkArm>& arm, X&& x) noexcept {
  constexpr int N = ElasticJointArm<LinkArm>::linkSize, n = ElasticJointArm<LinkArm>::n;
  if constexpr (N != Eigen::Dynamic && n != Eigen::Dynamic) {
    (void)arm;
    return x.template segment<n>(N);
  } else {
    return x.segment(arm.linkCoordinates(), arm.links());
  }
}
template <class LinkArm, class Derived>
auto jointPart(const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<Derived>& x) noexcept {
  constexpr int n = ElasticJointArm<LinkArm>::n;
  if constexpr (n != Eigen::Dynamic) {
    (void)arm;
    return x.template head<n>();
  } else {
    return x.head(arm.links());
  }
}
}  // namespace detail

/// The joint torques tau = k (theta_m / r - theta) + d (theta_m' / r - theta') at (x, xd).
template <class LinkArm, class DerivedX, class DerivedV>
typename LinkArm::JointVector jointTorques(
    const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedX>& x,
    const Eigen::MatrixBase<DerivedV>& xd) noexcept(LinkArm::Traits::fixedSize) {
  const int n = arm.links(), N = arm.linkCoordinates();
  const auto& r = arm.gearRatio();
  return (arm.jointStiffness().array() * (x.segment(N, n).array() / r.array() - x.head(n).array()) +
          arm.jointDamping().array() * (xd.segment(N, n).array() / r.array() - xd.head(n).array()))
      .matrix();
}

/// The motors' friction torques at the motor rates of xd: viscous w + coulomb tanh(w / smoothing).
template <class LinkArm, class DerivedV>
typename LinkArm::JointVector motorFriction(
    const ElasticJointArm<LinkArm>& arm,
    const Eigen::MatrixBase<DerivedV>& xd) noexcept(LinkArm::Traits::fixedSize) {
  const int n = arm.links(), N = arm.linkCoordinates();
  const auto w = xd.segment(N, n).array();
  return (arm.frictionViscous().array() * w +
          arm.frictionCoulomb().array() * (w / arm.frictionSmoothing().array()).tanh())
      .matrix();
}

/// Forward dynamics x'' of the elastic-joint arm under the motor torques u into data.qdd;
/// false (x'' all NaN) if the link model's B(q) is not positive definite. Allocates nothing,
/// also for DynamicArm.
template <class LinkArm, class Plan, class DerivedX, class DerivedV, class DerivedU>
bool forwardDynamics(const ElasticJointArm<LinkArm>& arm,
                     ArmData<ElasticJointArm<LinkArm>, Plan>& data,
                     const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedV>& xd,
                     const Eigen::MatrixBase<DerivedU>& u) noexcept {
  const LinkArm& links = arm.linkArm();
  const auto& A = arm.carrier();
  const auto J = arm.motorInertia().array();
  const auto r = arm.gearRatio().array();
  const auto w = detail::motorPart(arm, xd).array();
  data.tau = (arm.jointStiffness().array() *
                  (detail::motorPart(arm, x).array() / r - detail::jointPart(arm, x).array()) +
              arm.jointDamping().array() * (w / r - detail::jointPart(arm, xd).array()))
                 .matrix();
  data.motorForce = (u.array() - data.tau.array() / r - arm.frictionViscous().array() * w -
                     arm.frictionCoulomb().array() * (w / arm.frictionSmoothing().array()).tanh())
                        .matrix();
  // q''_0 = B^-1 (Q tau - h - K q - D q' - g), the factorisation of B kept in data.links
  const bool ok = forwardDynamics(links, data.links, detail::linkPart(arm, x),
                                  detail::linkPart(arm, xd), data.tau);
  auto qdd = detail::linkPart(arm, data.qdd);
  auto motors = detail::motorPart(arm, data.qdd);
  if (arm.coupling() == RotorCoupling::Complete) {
    data.correction.noalias() = A.transpose() * data.motorForce;
    data.links.factor.solveInPlace(links, data.correction);
    qdd = data.links.qdd - data.correction;
    motors = (data.motorForce.array() / J).matrix();
    motors.noalias() -= A * qdd;
  } else {
    // (B + A^T J A)^-1 = B^-1 - B^-1 A^T (J^-1 + A B^-1 A^T)^-1 A B^-1
    for (int i = 0; i < arm.links(); ++i) {
      data.correction = A.row(i).transpose();
      data.links.factor.solveInPlace(links, data.correction);
      data.solved.col(i) = data.correction;
    }
    data.capacitance.noalias() = A * data.solved;
    data.capacitance.diagonal() += J.inverse().matrix();
    data.capacitanceFactor.compute(data.capacitance);
    data.projected.noalias() = A * data.links.qdd;
    data.capacitanceFactor.solveInPlace(data.projected);
    qdd = data.links.qdd;
    qdd.noalias() -= data.solved * data.projected;
    motors = (data.motorForce.array() / J).matrix();
  }
  if (!ok) data.qdd.setConstant(std::nan(""));
  return ok;
}

/// Forward dynamics by value (a workspace made for the call).
template <class LinkArm, class DerivedX, class DerivedV, class DerivedU>
typename ElasticJointArm<LinkArm>::Vector forwardDynamics(
    const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedX>& x,
    const Eigen::MatrixBase<DerivedV>& xd,
    const Eigen::MatrixBase<DerivedU>& u) noexcept(LinkArm::Traits::fixedSize) {
  ArmData<ElasticJointArm<LinkArm>, plan::Automatic> data(arm);
  forwardDynamics(arm, data, x, xd, u);
  return data.qdd;
}

/// The mass matrix M(x) of the equations above: [[B + A^T J A, c A^T J], [c J A, J]].
template <class LinkArm, class DerivedX>
typename ElasticJointArm<LinkArm>::Matrix inertia(const ElasticJointArm<LinkArm>& arm,
                                                  const Eigen::MatrixBase<DerivedX>& x) {
  const int n = arm.links(), N = arm.linkCoordinates();
  const auto& A = arm.carrier();
  const auto J = arm.motorInertia().asDiagonal();
  typename ElasticJointArm<LinkArm>::Matrix M(N + n, N + n);
  M.topLeftCorner(N, N) = inertia(arm.linkArm(), x.head(N));
  M.topLeftCorner(N, N) += A.transpose() * J * A;
  M.topRightCorner(N, n) = arm.couplingFactor() * (A.transpose() * J);
  M.bottomLeftCorner(n, N) = M.topRightCorner(N, n).transpose();
  M.bottomRightCorner(n, n) = arm.motorInertia().asDiagonal();
  return M;
}

/// True if the link model's B(q) is positive definite (then M(x) is: J > 0).
template <class LinkArm, class DerivedX>
bool inertiaPositiveDefinite(
    const ElasticJointArm<LinkArm>& arm,
    const Eigen::MatrixBase<DerivedX>& x) noexcept(LinkArm::Traits::fixedSize) {
  return inertiaPositiveDefinite(arm.linkArm(), x.head(arm.linkCoordinates()));
}

/// Kinetic energy: the links' and the rotors' (elastic_joint_arm.hpp).
template <class LinkArm, class DerivedX, class DerivedV>
double kineticEnergy(const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedX>& x,
                     const Eigen::MatrixBase<DerivedV>& xd) noexcept(LinkArm::Traits::fixedSize) {
  const int n = arm.links(), N = arm.linkCoordinates();
  const typename LinkArm::JointVector carried = arm.carrier() * xd.head(N);
  const auto spin = xd.segment(N, n).array();
  const double rotors =
      0.5 * (arm.motorInertia().array() *
             (carried.array().square() + 2.0 * arm.couplingFactor() * carried.array() * spin +
              spin.square()))
                .sum();
  return kineticEnergy(arm.linkArm(), x.head(N), xd.head(N)) + rotors;
}

/// Elastic energy: the links' and the joint springs' 1/2 k (theta_m / r - theta)^2.
template <class LinkArm, class DerivedX>
double elasticEnergy(const ElasticJointArm<LinkArm>& arm,
                     const Eigen::MatrixBase<DerivedX>& x) noexcept {
  const int n = arm.links(), N = arm.linkCoordinates();
  const auto twist = x.segment(N, n).array() / arm.gearRatio().array() - x.head(n).array();
  return elasticEnergy(arm.linkArm(), x.head(N)) +
         0.5 * (arm.jointStiffness().array() * twist.square()).sum();
}

/// Total energy, conserved by the undamped arm without friction and motor torques.
template <class LinkArm, class DerivedX, class DerivedV>
double totalEnergy(const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedX>& x,
                   const Eigen::MatrixBase<DerivedV>& xd) noexcept(LinkArm::Traits::fixedSize) {
  const int N = arm.linkCoordinates();
  return kineticEnergy(arm, x, xd) + elasticEnergy(arm, x) +
         gravitationalEnergy(arm.linkArm(), x.head(N));
}

/// The power the arm loses at (x, xd) [W]: the link model's damping qd^T D qd, the joints'
/// d (theta_m' / r - theta')^2 and the motor friction's f theta_m' (dE/dt = u^T theta_m' - this).
template <class LinkArm, class DerivedX, class DerivedV>
double dissipatedPower(const ElasticJointArm<LinkArm>& arm, const Eigen::MatrixBase<DerivedX>& x,
                       const Eigen::MatrixBase<DerivedV>& xd) noexcept(LinkArm::Traits::fixedSize) {
  (void)x;
  const int n = arm.links(), N = arm.linkCoordinates();
  const auto slip = xd.segment(N, n).array() / arm.gearRatio().array() - xd.head(n).array();
  return xd.head(N).dot(arm.linkArm().dampingDiagonal().cwiseProduct(xd.head(N))) +
         (arm.jointDamping().array() * slip.square()).sum() +
         xd.segment(N, n).dot(motorFriction(arm, xd));
}

/// The tip, as the link model's at q.
template <class LinkArm, class DerivedX>
Eigen::Vector2d tipPosition(
    const ElasticJointArm<LinkArm>& arm,
    const Eigen::MatrixBase<DerivedX>& x) noexcept(LinkArm::Traits::fixedSize) {
  return tipPosition(arm.linkArm(), x.head(arm.linkCoordinates()));
}

/// Each link's tip deflection y_i(l_i), as the link model's at q.
template <class LinkArm, class DerivedX>
typename LinkArm::JointVector tipDeflections(
    const ElasticJointArm<LinkArm>& arm,
    const Eigen::MatrixBase<DerivedX>& x) noexcept(LinkArm::Traits::fixedSize) {
  return tipDeflections(arm.linkArm(), x.head(arm.linkCoordinates()));
}

namespace detail {
/// The reason an integration names where B(q) is not positive definite: the link model's.
template <class LinkArm, class DerivedX>
std::string indefiniteInertiaReason(const ElasticJointArm<LinkArm>& arm,
                                    const Eigen::MatrixBase<DerivedX>& x) {
  return indefiniteInertiaReason(arm.linkArm(), x.head(arm.linkCoordinates()));
}
}  // namespace detail

}  // namespace flexlink
