/// \file
/// Inverse dynamics of the actuated part of a flexible arm: the joint torques that give
/// prescribed joint accelerations with the deflections free (computed torque for a flexible arm).
///
/// Partition eq. (25) over the joints theta and the deflections delta:
///   [B_tt B_td] [theta'']   [f_t]   [u]
///   [B_dt B_dd] [delta''] + [f_d] = [0],   f = h + K q + D qd + g.
/// The deflection rows give delta'' = -B_dd^-1 (f_d + B_dt theta''); the joint rows then give
/// u = B_tt theta'' + B_td delta'' + f_t. Both models; noexcept, allocation-free for fixed sizes.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <limits>

#include "flexlink/arm/dynamics.hpp"

namespace flexlink {

/// Result of jointSpaceInverseDynamics.
template <class ArmT>
struct JointSpaceInverseDynamics {
  typename ArmT::JointVector torque;   ///< u (n entries)
  typename ArmT::Vector acceleration;  ///< qdd = (theta'' as given, delta'' that follows)
  bool positiveDefinite = true;        ///< false if B_dd was not (then all NaN)
};

/// Joint torques u and deflection accelerations for joint accelerations `jointAcceleration`
/// (n entries) at (q, qd).
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
JointSpaceInverseDynamics<ArmT> jointSpaceInverseDynamics(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
    const Eigen::MatrixBase<DerivedA>& jointAcceleration) noexcept(ArmT::Traits::fixedSize) {
  using Traits = typename ArmT::Traits;
  constexpr int M = Traits::deflections;
  const int n = arm.links(), N = arm.coordinates(), m = N - n;
  eigen_assert(q.size() == N && qd.size() == N && jointAcceleration.size() == n);
  typename ArmT::Matrix B(N, N);
  typename ArmT::Vector f(N);
  detail::inertiaAndBias(arm, q, qd, B, f);
  f += elasticAndDampingForces(arm, q, qd);
  if (arm.hasGravity()) {
    typename ArmT::Vector g(N);
    generalizedGravity(arm, q, g);
    f += g;
  }
  JointSpaceInverseDynamics<ArmT> out;
  out.acceleration.resize(N);
  out.acceleration.head(n) = jointAcceleration;
  if (m > 0) {
    using DeflectionMatrix = Eigen::Matrix<double, M, M>;
    using DeflectionVector = Eigen::Matrix<double, M, 1>;
    const DeflectionMatrix Bdd = B.bottomRightCorner(m, m);
    DeflectionVector rhs = -f.tail(m);
    rhs.noalias() -= B.bottomLeftCorner(m, n) * jointAcceleration;
    const Eigen::LLT<DeflectionMatrix> llt(Bdd);
    out.positiveDefinite = llt.info() == Eigen::Success;
    if (out.positiveDefinite) {
      out.acceleration.tail(m) = llt.solve(rhs);
    } else {
      out.acceleration.tail(m).setConstant(std::numeric_limits<double>::quiet_NaN());
    }
  }
  out.torque.resize(n);
  out.torque = f.head(n);
  out.torque.noalias() += B.topRows(n) * out.acceleration;
  return out;
}

}  // namespace flexlink
