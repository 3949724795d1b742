/// \file
/// The discrete-time linearisation of one RK4 step (rk4.hpp, input held over the step) at any
/// state, for MPC, iLQR and extended Kalman filters: x_{k+1} = Phi(x_k, u_k), x = (q, qd),
///   A_d = d Phi / d x,  B_d = d Phi / d u,
/// the exact derivative of the step (not of the continuous flow): the chain rule through the four
/// stages with the forward dynamics derivatives of derivatives.hpp,
///   J_1 = F_1,  J_2 = F_2 (I + dt/2 J_1),  J_3 = F_3 (I + dt/2 J_2),  J_4 = F_4 (I + dt J_3),
///   A_d = I + dt/6 (J_1 + 2 J_2 + 2 J_3 + J_4), F_s = [[0, I], [dqdd/dq, dqdd/dqd]] at stage s,
/// and likewise for u. noexcept; no allocation for fixed sizes.
#pragma once

#include <Eigen/Core>

#include "flexlink/arm/derivatives.hpp"
#include "flexlink/arm/linearization.hpp"

namespace flexlink {

/// One linearised RK4 step: the state it ends in and its Jacobians.
template <class ArmT>
struct Rk4Linearization {
  typename ArmT::Vector q, qd;                   ///< Phi(x, u)
  typename Linearization<ArmT>::StateMatrix A;   ///< d Phi / d x (2N x 2N)
  typename Linearization<ArmT>::InputMatrix Bu;  ///< d Phi / d u (2N x n)
};

namespace detail {
/// The chain rule through the stages; `evaluate(q, qd)` fills `d` (qdd and its derivatives).
template <class ArmT, class DerivedQ, class DerivedV, class Derivatives, class Evaluate>
bool rk4LinearizationWith(const ArmT& arm, double dt, const Eigen::MatrixBase<DerivedQ>& q,
                          const Eigen::MatrixBase<DerivedV>& qd, Derivatives& d,
                          Evaluate&& evaluate,
                          Rk4Linearization<ArmT>& out) noexcept(ArmT::Traits::fixedSize) {
  using Vector = typename ArmT::Vector;
  using StateMatrix = typename Linearization<ArmT>::StateMatrix;
  using InputMatrix = typename Linearization<ArmT>::InputMatrix;
  const int n = arm.links(), N = arm.coordinates();
  bool ok = true;
  // J = F (Jx), Ju = F (Jux) + [0; dqdd/du] for F = [[0, I], [dqdd/dq, dqdd/dqd]]
  const auto stage = [&](const Vector& qs, const Vector& vs, const StateMatrix& Jx,
                         const InputMatrix& Jux, StateMatrix& J, InputMatrix& Ju, Vector& acc) {
    ok = evaluate(qs, vs) && ok;
    acc = d.qdd;
    J.resize(2 * N, 2 * N);
    Ju.resize(2 * N, n);
    J.topRows(N) = Jx.bottomRows(N);
    J.bottomRows(N).noalias() = d.dqddDq * Jx.topRows(N);
    J.bottomRows(N).noalias() += d.dqddDqd * Jx.bottomRows(N);
    Ju.topRows(N) = Jux.bottomRows(N);
    Ju.bottomRows(N) = d.dqddDu;
    Ju.bottomRows(N).noalias() += d.dqddDq * Jux.topRows(N);
    Ju.bottomRows(N).noalias() += d.dqddDqd * Jux.bottomRows(N);
  };
  const StateMatrix identity = StateMatrix::Identity(2 * N, 2 * N);
  StateMatrix J1, J2, J3, J4, Jx;
  InputMatrix U1, U2, U3, U4, Jux = InputMatrix::Zero(2 * N, n);
  Vector a1(N), a2(N), a3(N), a4(N);
  stage(q, qd, identity, Jux, J1, U1, a1);
  const Vector q2 = q + 0.5 * dt * qd, v2 = qd + 0.5 * dt * a1;
  Jx = identity + 0.5 * dt * J1;
  Jux = 0.5 * dt * U1;
  stage(q2, v2, Jx, Jux, J2, U2, a2);
  const Vector q3 = q + 0.5 * dt * v2, v3 = qd + 0.5 * dt * a2;
  Jx = identity + 0.5 * dt * J2;
  Jux = 0.5 * dt * U2;
  stage(q3, v3, Jx, Jux, J3, U3, a3);
  const Vector q4 = q + dt * v3, v4 = qd + dt * a3;
  Jx = identity + dt * J3;
  Jux = dt * U3;
  stage(q4, v4, Jx, Jux, J4, U4, a4);
  out.q = q + (dt / 6.0) * (qd + 2.0 * v2 + 2.0 * v3 + v4);
  out.qd = qd + (dt / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  out.A = identity + (dt / 6.0) * (J1 + 2.0 * J2 + 2.0 * J3 + J4);
  out.Bu = (dt / 6.0) * (U1 + 2.0 * U2 + 2.0 * U3 + U4);
  return ok;
}
}  // namespace detail

/// Linearises the RK4 step of length dt from (q, qd) under the held input u; false (and NaN) if
/// B is not positive definite at a stage.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
bool rk4Linearization(const ArmT& arm, double dt, const Eigen::MatrixBase<DerivedQ>& q,
                      const Eigen::MatrixBase<DerivedV>& qd, const Eigen::MatrixBase<DerivedU>& u,
                      Rk4Linearization<ArmT>& out) noexcept(ArmT::Traits::fixedSize) {
  ForwardDynamicsDerivatives<ArmT> d;
  return detail::rk4LinearizationWith(
      arm, dt, q, qd, d,
      [&](const typename ArmT::Vector& qs, const typename ArmT::Vector& vs) {
        return forwardDynamicsDerivatives(arm, qs, vs, u, d);
      },
      out);
}

/// The same with the workspace of derivatives.hpp (its dense path for the first-order model).
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedU>
bool rk4Linearization(const ArmT& arm, DerivativesData<ArmT, Plan>& data, double dt,
                      const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                      const Eigen::MatrixBase<DerivedU>& u,
                      Rk4Linearization<ArmT>& out) noexcept(ArmT::Traits::fixedSize) {
  return detail::rk4LinearizationWith(
      arm, dt, q, qd, data,
      [&](const typename ArmT::Vector& qs, const typename ArmT::Vector& vs) {
        return forwardDynamicsDerivatives(arm, data, qs, vs, u);
      },
      out);
}

}  // namespace flexlink
