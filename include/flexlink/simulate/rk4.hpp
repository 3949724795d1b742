/// \file
/// Fixed-step fourth-order Runge-Kutta integration of x = (q, qd) under eq. (25), as in the
/// paper's Sec. VII (1 ms step, 2 s). Header-only; no allocation per step for fixed sizes.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <type_traits>

#include "flexlink/arm/dynamics.hpp"
#include "flexlink/arm/position_terms.hpp"
#include "flexlink/simulate/trajectory.hpp"

namespace flexlink {

/// Options of the fixed-step driver.
struct Rk4Options {
  double step = 1e-3;       ///< dt [s]
  double duration = 2.0;    ///< t1 - t0 [s]
  double startTime = 0.0;   ///< t0 [s]
  double outputStep = 0.0;  ///< sample spacing [s]; 0: every step. Rounded to a multiple of dt
  /// true: u is evaluated once per step at (t_n, q_n, qd_n) and held (a sampled controller,
  /// exact for piecewise-constant inputs that switch on the grid); false: at every stage.
  bool holdInput = true;
};

/// How an RK4 step samples the input u(t, q, qd).
enum class InputSampling {
  Held,       ///< once at the step's start, held over the step (a sampled controller)
  EveryStage  ///< at each of the four stages (a continuous input)
};

/// The workspace of rk4Step (createData-style: sized once for an arm, then allocation-free,
/// also for DynamicArm): the dynamics' workspace, the stage vectors, and the input the last step
/// applied. `Plan` is the dynamics' evaluation plan (evaluation_plan.hpp).
template <class ArmT, class Plan = plan::Automatic>
struct Rk4Data {
  using Vector = typename ArmT::Vector;
  using JointVector = typename ArmT::JointVector;
  using Positions =
      std::conditional_t<detail::hasPositionTerms<ArmT, Plan>,
                         std::array<detail::PositionTerms<ArmT>, 2>, detail::NoStorage>;

  explicit Rk4Data(const ArmT& arm)
      : dynamics(arm),
        u(JointVector::Zero(arm.links())),
        k1(arm.coordinates()),
        k2(arm.coordinates()),
        k3(arm.coordinates()),
        k4(arm.coordinates()),
        qs(arm.coordinates()),
        v2(arm.coordinates()),
        v3(arm.coordinates()),
        v4(arm.coordinates()),
        positions(makePositions(arm)) {}

  ArmData<ArmT, Plan> dynamics;  ///< the stages' workspace (B, h, factorisation)
  JointVector u;                 ///< the input of the last step (Held) or of its last stage
  Vector k1, k2, k3, k4;         ///< stage accelerations
  Vector qs, v2, v3, v4;         ///< stage positions (one at a time) and rates
  /// The position terms of the odd and the even stages, for arms evaluated by their kernel
  /// (detail::PositionTerms: each is formed during the stage before its own)
  Positions positions;

 private:
  static Positions makePositions(const ArmT& arm) {
    if constexpr (detail::hasPositionTerms<ArmT, Plan>) {
      return Positions{detail::PositionTerms<ArmT>(arm), detail::PositionTerms<ArmT>(arm)};
    } else {
      return {};
    }
  }
};

namespace detail {
/// rk4Step with each stage's position terms formed during the stage before (PositionTerms):
/// stages 1 and 3 on positions[0], 2 and 4 on positions[1]. `ready`: positions[0] already holds
/// q's (the last step's look-ahead); `lookAhead`: form the next step's first position terms at
/// the last stage. The arithmetic of the stages through forwardDynamics, in its order.
template <class ArmT, class Plan, class Input>
bool rk4StepSplit(const ArmT& arm, Rk4Data<ArmT, Plan>& data, Input&& input, double t, double dt,
                  typename ArmT::Vector& q, typename ArmT::Vector& qd, InputSampling sampling,
                  bool ready, bool lookAhead) {
  using Vector = typename ArmT::Vector;
  auto& dyn = data.dynamics;
  PositionTerms<ArmT>& odd = data.positions[0];
  PositionTerms<ArmT>& even = data.positions[1];
  const bool held = sampling == InputSampling::Held;
  if (!ready) {
    odd.q = q;
    computePositionTerms(arm, dyn, odd);
  }
  bool ok = true;
  // h at the stage's rates (on the serial chain), the next stage's position terms (off it),
  // then the solve
  const auto rates = [&](double time, const PositionTerms<ArmT>& p, const Vector& v) {
    if (!held) data.u = input(time, p.q, v);
    rateTerms(arm, dyn, p, v);
  };
  const auto solve = [&](const PositionTerms<ArmT>& p, const Vector& v, Vector& k) {
    ok = solveFromTerms(arm, dyn, p, v, data.u, k) && ok;
  };
  if (held) data.u = input(t, q, qd);
  rates(t, odd, qd);
  even.q = q + 0.5 * dt * qd;
  computePositionTerms(arm, dyn, even);
  solve(odd, qd, data.k1);
  data.v2 = qd + 0.5 * dt * data.k1;
  rates(t + 0.5 * dt, even, data.v2);
  odd.q = q + 0.5 * dt * data.v2;
  computePositionTerms(arm, dyn, odd);
  solve(even, data.v2, data.k2);
  data.v3 = qd + 0.5 * dt * data.k2;
  rates(t + 0.5 * dt, odd, data.v3);
  even.q = q + dt * data.v3;
  computePositionTerms(arm, dyn, even);
  solve(odd, data.v3, data.k3);
  data.v4 = qd + dt * data.k3;
  rates(t + dt, even, data.v4);
  if (lookAhead) {
    odd.q = q + (dt / 6.0) * (qd + 2.0 * data.v2 + 2.0 * data.v3 + data.v4);
    computePositionTerms(arm, dyn, odd);
  }
  solve(even, data.v4, data.k4);
  if (lookAhead) {
    q = odd.q;
  } else {
    q += (dt / 6.0) * (qd + 2.0 * data.v2 + 2.0 * data.v3 + data.v4);
  }
  qd += (dt / 6.0) * (data.k1 + 2.0 * data.k2 + 2.0 * data.k3 + data.k4);
  return ok;
}
}  // namespace detail

/// One RK4 step of eq. (25) from (q, qd) at time t over dt, in place. The input is called as
/// u(t, q, qd) once (Held) or at every stage, and its value is left in data.u. Returns false if
/// B(q) was not positive definite at a stage (q, qd are then NaN). Allocation-free with the
/// workspace (also for DynamicArm, given an input that does not allocate); noexcept for fixed
/// sizes and a noexcept input.
template <class ArmT, class Plan, class Input>
bool rk4Step(const ArmT& arm, Rk4Data<ArmT, Plan>& data, Input&& input, double t, double dt,
             typename ArmT::Vector& q, typename ArmT::Vector& qd,
             InputSampling sampling =
                 InputSampling::Held) noexcept(ArmT::Traits::fixedSize&& noexcept(input(t, q,
                                                                                        qd))) {
  if constexpr (detail::hasPositionTerms<ArmT, Plan>) {
    if (detail::splitsForwardDynamics<Plan>(arm)) {
      return detail::rk4StepSplit(arm, data, input, t, dt, q, qd, sampling, false, false);
    }
  }
  const bool held = sampling == InputSampling::Held;
  bool ok = true;
  const auto stage = [&](double time, const typename ArmT::Vector& qStage,
                         const typename ArmT::Vector& vStage, typename ArmT::Vector& out) {
    if (!held) data.u = input(time, qStage, vStage);
    ok = forwardDynamics(arm, data.dynamics, qStage, vStage, data.u) && ok;
    out = data.dynamics.qdd;
  };
  if (held) data.u = input(t, q, qd);
  stage(t, q, qd, data.k1);
  data.qs = q + 0.5 * dt * qd;
  data.v2 = qd + 0.5 * dt * data.k1;
  stage(t + 0.5 * dt, data.qs, data.v2, data.k2);
  data.qs = q + 0.5 * dt * data.v2;
  data.v3 = qd + 0.5 * dt * data.k2;
  stage(t + 0.5 * dt, data.qs, data.v3, data.k3);
  data.qs = q + dt * data.v3;
  data.v4 = qd + dt * data.k3;
  stage(t + dt, data.qs, data.v4, data.k4);
  q += (dt / 6.0) * (qd + 2.0 * data.v2 + 2.0 * data.v3 + data.v4);
  qd += (dt / 6.0) * (data.k1 + 2.0 * data.k2 + 2.0 * data.k3 + data.k4);
  return ok;
}

namespace detail {
/// After a step from (q, qd) ended non-finite: the offset (0, dt/2 or dt) of the first stage whose
/// position has a B(q) that is not positive definite, replaying the stages with the input u held
/// (the input is not called again), or -1 if every stage position has a definite B.
template <class ArmT>
double rk4IndefiniteStage(const ArmT& arm, double dt, const typename ArmT::Vector& q,
                          const typename ArmT::Vector& qd, const typename ArmT::JointVector& u) {
  using Vector = typename ArmT::Vector;
  if (!allFinite(u)) return -1.0;                 // the input is the cause
  const auto indefinite = [&](const Vector& x) {  // (a non-finite stage state: another cause)
    return allFinite(x) && !inertiaPositiveDefinite(arm, x);
  };
  if (indefinite(q)) return 0.0;
  const Vector k1 = forwardDynamics(arm, q, qd, u);
  const Vector q2 = q + 0.5 * dt * qd, v2 = qd + 0.5 * dt * k1;
  if (indefinite(q2)) return 0.5 * dt;
  const Vector k2 = forwardDynamics(arm, q2, v2, u);
  const Vector q3 = q + 0.5 * dt * v2, v3 = qd + 0.5 * dt * k2;
  if (indefinite(q3)) return 0.5 * dt;
  const Vector q4 = q + dt * v3;
  if (indefinite(q4)) return dt;
  return -1.0;
}
}  // namespace detail

/// Integrates from (q0, qd0) over [t0, t0 + duration] with RK4 and appends samples to `out`
/// (t, q, qd, u, tip, tip deflections, energy): a Trajectory, or any recorder with its clear /
/// reserve / record / stats / wallSeconds (an exception from record() ends the run). Throws
/// IntegrationError, keeping the samples so far, if the state becomes non-finite (naming a B(q)
/// that is not positive definite when that is the cause). `Plan` (evaluation_plan.hpp) evaluates
/// the dynamics: `simulateRk4<plan::Table>(arm, ...)`.
template <class Plan = plan::Automatic, class ArmT, class Input, class DerivedQ, class DerivedV,
          class Recorder>
void simulateRk4(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0,
                 const Eigen::MatrixBase<DerivedV>& qd0, Input&& input, const Rk4Options& options,
                 Recorder& out) {
  arm.checkCoordinates(q0, "q0");
  arm.checkCoordinates(qd0, "qd0");
  detail::requirePositive("rk4.step", options.step);
  detail::requirePositive("duration", options.duration);
  detail::requireNonNegative("output_step", options.outputStep);
  const auto start = std::chrono::steady_clock::now();
  const long steps = std::lround(options.duration / options.step);
  const long every = std::max(1L, std::lround(options.outputStep / options.step));
  auto requireMultiple = [&](const char* name, double value, long count) {
    if (std::abs(count * options.step - value) > 1e-9 * value) {
      throw InvalidParameter(std::string(name) + " = " + detail::formatValue(value) +
                             " is not a whole number of RK4 steps of " +
                             detail::formatValue(options.step) + " s");
    }
  };
  requireMultiple("duration", options.duration, steps);
  if (options.outputStep > 0.0) requireMultiple("output_step", options.outputStep, every);
  out.clear();
  out.reserve(static_cast<std::size_t>(steps / every + 2));
  typename ArmT::Vector q = q0, qd = qd0, qPrevious = q0, qdPrevious = qd0;
  const double dt0 = options.step;
  Rk4Data<ArmT, Plan> data(arm);
  const InputSampling sampling =
      options.holdInput ? InputSampling::Held : InputSampling::EveryStage;
  typename ArmT::JointVector& u = data.u;
  u = input(options.startTime, q, qd);
  out.record(arm, options.startTime, q, qd, u);
  // (an arm evaluated by its kernel: each step's first position terms from the step before)
  [[maybe_unused]] const bool split = detail::splitsForwardDynamics<Plan>(arm);
  const auto step = [&](long k, double t) {
    if constexpr (detail::hasPositionTerms<ArmT, Plan>) {
      if (split)
        return detail::rk4StepSplit(arm, data, input, t, options.step, q, qd, sampling, k > 0,
                                    true);
    }
    return rk4Step(arm, data, input, t, options.step, q, qd, sampling);
  };
  for (long k = 0; k < steps; ++k) {
    const double t = options.startTime + k * options.step;
    qPrevious = q;
    qdPrevious = qd;
    step(k, t);
    ++out.stats.steps;
    out.stats.rhsEvaluations += 4;
    const double tNext = options.startTime + (k + 1) * options.step;
    if (!detail::allFinite(q) || !detail::allFinite(qd)) {
      out.wallSeconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      const double stage = detail::rk4IndefiniteStage(arm, dt0, qPrevious, qdPrevious, u);
      if (stage >= 0.0) {
        throw IntegrationError("RK4: B(q) is not positive definite", t + stage,
                               detail::indefiniteInertiaReason(arm, qPrevious));
      }
      throw IntegrationError(detail::allFinite(u) ? "RK4: the state became non-finite"
                                                  : "RK4: the input became non-finite",
                             tNext);
    }
    if ((k + 1) % every == 0 || k + 1 == steps) {
      const typename ArmT::JointVector uNext = input(tNext, q, qd);  // applied from tNext on
      out.record(arm, tNext, q, qd, uNext);
    }
  }
  out.stats.lastStep = options.step;
  out.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace flexlink
