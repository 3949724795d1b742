/// \file
/// Prescribed joint motion: theta(t), theta'(t), theta''(t) given, the deflections integrated,
/// the joint torques that realise the motion returned (inverse dynamics of the flexible arm
/// along a planned trajectory, for feedforward design). Both models.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <string>

#include "flexlink/arm/joint_space_dynamics.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "flexlink/simulate/trajectory.hpp"

namespace flexlink {

/// Smooth analytic joint trajectories, per joint (n entries each).
template <int Links>
class JointMotion {
 public:
  using JointVector = Eigen::Matrix<double, Links, 1>;
  enum class Kind {
    RestToRest,  ///< cycloidal: from `start` by `amplitude` over [0, duration], at rest at both
                 ///< ends
    SpinUp,      ///< Kane, Ryan and Banerjee (1987): from rest to the rate `amplitude` over
                 ///< [0, duration] with theta'' = (Omega/T)(1 - cos(2 pi t/T)), then constant rate
  };
  struct Sample {
    JointVector position, velocity, acceleration;
  };

  static JointMotion restToRest(const JointVector& start, const JointVector& amplitude,
                                double duration) {
    return JointMotion(Kind::RestToRest, start, amplitude, duration);
  }
  static JointMotion spinUp(const JointVector& start, const JointVector& rate, double duration) {
    return JointMotion(Kind::SpinUp, start, rate, duration);
  }

  Kind kind() const noexcept { return kind_; }
  double duration() const noexcept { return duration_; }
  int joints() const noexcept { return static_cast<int>(start_.size()); }

  /// theta, theta', theta'' at time t (t < 0: at rest at the start).
  Sample operator()(double t) const noexcept {
    const double T = duration_, tau = std::min(std::max(t, 0.0), T) / T;
    const double w = 2.0 * M_PI;
    Sample s{start_, start_, start_};
    double p = 0.0, v = 0.0, a = 0.0;  // of a unit amplitude
    if (kind_ == Kind::RestToRest) {
      p = tau - std::sin(w * tau) / w;
      v = (1.0 - std::cos(w * tau)) / T;
      a = w * std::sin(w * tau) / (T * T);
    } else if (t <= T) {
      const double c = std::max(t, 0.0);
      p = (c * c / 2.0 + (T / w) * (T / w) * (std::cos(w * tau) - 1.0)) / T;
      v = (c - (T / w) * std::sin(w * tau)) / T;
      a = (1.0 - std::cos(w * tau)) / T;
    } else {
      p = t - T / 2.0;
      v = 1.0;
      a = 0.0;
    }
    s.position = start_ + p * amplitude_;
    s.velocity = v * amplitude_;
    s.acceleration = a * amplitude_;
    return s;
  }

 private:
  JointMotion(Kind kind, const JointVector& start, const JointVector& amplitude, double duration)
      : kind_(kind), start_(start), amplitude_(amplitude), duration_(duration) {
    detail::requirePositive("joint_motion.duration", duration);
    detail::requireSize("joint_motion.amplitude", static_cast<long>(amplitude.size()),
                        static_cast<long>(start.size()));
    for (int i = 0; i < start.size(); ++i) {
      detail::requireFinite("joint_motion.start[" + std::to_string(i) + "]", start(i));
      detail::requireFinite("joint_motion.amplitude[" + std::to_string(i) + "]", amplitude(i));
    }
  }
  Kind kind_;
  JointVector start_, amplitude_;
  double duration_;
};

/// Follows `motion` from the deflections (delta0, deltaDot0) (N - n entries) with RK4 over
/// [t0, t0 + duration] (Rk4Options; holdInput is not used: the joint accelerations are exact at
/// every stage), recording (t, q, qd, u) with u the joint torques that realise the motion
/// (jointSpaceInverseDynamics). Throws IntegrationError if the state becomes non-finite.
template <class ArmT, class Motion, class DerivedD, class DerivedV, class Recorder>
void simulateJointMotion(const ArmT& arm, const Motion& motion,
                         const Eigen::MatrixBase<DerivedD>& delta0,
                         const Eigen::MatrixBase<DerivedV>& deltaDot0, const Rk4Options& options,
                         Recorder& out) {
  using Vector = typename ArmT::Vector;
  const int n = arm.links(), N = arm.coordinates(), m = N - n;
  detail::requireSize("initial deflections", static_cast<long>(delta0.size()), m);
  detail::requireSize("initial deflection rates", static_cast<long>(deltaDot0.size()), m);
  detail::requireSize("joint_motion joints", motion.joints(), n);
  detail::requirePositive("rk4.step", options.step);
  detail::requirePositive("duration", options.duration);
  const auto start = std::chrono::steady_clock::now();
  const long steps = std::lround(options.duration / options.step);
  const long every = std::max(1L, std::lround(options.outputStep / options.step));
  Vector q(N), qd(N);
  q.tail(m) = delta0;
  qd.tail(m) = deltaDot0;
  // deflection accelerations at time t for deflection state (d, dd); fills q, qd, u at t
  typename ArmT::JointVector u(n);
  const auto accelerations = [&](double t, Vector& qs, Vector& qds) {
    const auto s = motion(t - options.startTime);
    qs.head(n) = s.position;
    qds.head(n) = s.velocity;
    const JointSpaceInverseDynamics<ArmT> id =
        jointSpaceInverseDynamics(arm, qs, qds, s.acceleration);
    u = id.torque;
    return Vector(id.acceleration);
  };
  out.clear();
  out.reserve(static_cast<std::size_t>(steps / every + 2));
  accelerations(options.startTime, q, qd);
  out.record(arm, options.startTime, q, qd, u);
  const double dt = options.step;
  for (long k = 0; k < steps; ++k) {
    const double t = options.startTime + k * dt;
    Vector q1 = q, v1 = qd;
    const Vector a1 = accelerations(t, q1, v1);
    Vector q2 = q, v2 = qd;
    q2.tail(m) += 0.5 * dt * v1.tail(m);
    v2.tail(m) += 0.5 * dt * a1.tail(m);
    const Vector a2 = accelerations(t + 0.5 * dt, q2, v2);
    Vector q3 = q, v3 = qd;
    q3.tail(m) += 0.5 * dt * v2.tail(m);
    v3.tail(m) += 0.5 * dt * a2.tail(m);
    const Vector a3 = accelerations(t + 0.5 * dt, q3, v3);
    Vector q4 = q, v4 = qd;
    q4.tail(m) += dt * v3.tail(m);
    v4.tail(m) += dt * a3.tail(m);
    const Vector a4 = accelerations(t + dt, q4, v4);
    q.tail(m) += (dt / 6.0) * (v1.tail(m) + 2.0 * v2.tail(m) + 2.0 * v3.tail(m) + v4.tail(m));
    qd.tail(m) += (dt / 6.0) * (a1.tail(m) + 2.0 * a2.tail(m) + 2.0 * a3.tail(m) + a4.tail(m));
    ++out.stats.steps;
    out.stats.rhsEvaluations += 4;
    const double tNext = options.startTime + (k + 1) * dt;
    accelerations(tNext, q, qd);  // joints at tNext, and the torque there
    if (!detail::allFinite(q) || !detail::allFinite(qd) || !detail::allFinite(u)) {
      out.wallSeconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      throw IntegrationError("joint motion: the state became non-finite", tNext);
    }
    if ((k + 1) % every == 0 || k + 1 == steps) out.record(arm, tNext, q, qd, u);
  }
  out.stats.lastStep = dt;
  out.wallSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace flexlink
