/// \file
/// Prescribed joint motion: theta(t), theta'(t), theta''(t) given, the deflections integrated,
/// the joint torques that realise the motion returned (inverse dynamics of the flexible arm
/// along a planned trajectory, for feedforward design). Both models.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <boost/math/interpolators/quintic_hermite.hpp>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "flexlink/arm/joint_space_dynamics.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "flexlink/simulate/trajectory.hpp"

namespace flexlink {

/// Joint trajectories, per joint (n entries each): smooth analytic ones, or a table of
/// (t, theta, theta', theta'') rows interpolated by quintic Hermite polynomials (Boost.Math:
/// position, rate and acceleration consistent, twice continuously differentiable).
template <int Links>
class JointMotion {
 public:
  using JointVector = Eigen::Matrix<double, Links, 1>;
  enum class Kind {
    RestToRest,  ///< cycloidal: from `start` by `amplitude` over [0, duration], at rest at both
                 ///< ends
    SpinUp,      ///< Kane, Ryan and Banerjee (1987): from rest to the rate `amplitude` over
                 ///< [0, duration] with theta'' = (Omega/T)(1 - cos(2 pi t/T)), then constant rate
    Table,       ///< rows (t_k, theta_k, theta'_k, theta''_k), t_0 = 0; held at the last row's
                 ///< time with its rate and acceleration beyond it (so the run should end there)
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
  /// From rows of times (strictly increasing from 0, at least 2) and the joints' positions,
  /// rates and accelerations at them (one column per row); throws InvalidParameter naming the
  /// first bad entry (DimensionMismatch for sizes).
  static JointMotion table(const std::vector<double>& times, const Eigen::MatrixXd& positions,
                           const Eigen::MatrixXd& rates, const Eigen::MatrixXd& accelerations) {
    const long rows = static_cast<long>(times.size()), n = positions.rows();
    if (rows < 2) {
      throw InvalidParameter("joint_motion.table: at least 2 rows, got " + std::to_string(rows));
    }
    detail::requireSize("joint_motion.table rows", static_cast<long>(positions.cols()), rows);
    detail::requireSize("joint_motion.table rates", static_cast<long>(rates.cols()), rows);
    detail::requireSize("joint_motion.table accelerations", static_cast<long>(accelerations.cols()),
                        rows);
    detail::requireSize("joint_motion.table rates (joints)", static_cast<long>(rates.rows()), n);
    detail::requireSize("joint_motion.table accelerations (joints)",
                        static_cast<long>(accelerations.rows()), n);
    if (times[0] != 0.0) {
      throw InvalidParameter("joint_motion.table[0]: the first time must be 0, got " +
                             detail::formatValue(times[0]));
    }
    for (long k = 0; k < rows; ++k) {
      const std::string row = "joint_motion.table[" + std::to_string(k) + "]";
      detail::requireFinite(row + ".t", times[static_cast<std::size_t>(k)]);
      if (k > 0 && !(times[static_cast<std::size_t>(k)] > times[static_cast<std::size_t>(k) - 1])) {
        throw InvalidParameter(row + ".t: times must increase, got " +
                               detail::formatValue(times[static_cast<std::size_t>(k)]) + " after " +
                               detail::formatValue(times[static_cast<std::size_t>(k) - 1]));
      }
      for (long i = 0; i < n; ++i) {
        detail::requireFinite(row + ".theta", positions(i, k));
        detail::requireFinite(row + ".theta_dot", rates(i, k));
        detail::requireFinite(row + ".theta_ddot", accelerations(i, k));
      }
    }
    JointMotion m(Kind::Table, positions.col(0), JointVector::Zero(n), times.back());
    for (long i = 0; i < n; ++i) {
      std::vector<double> x = times, y(static_cast<std::size_t>(rows)),
                          v(static_cast<std::size_t>(rows)), a(static_cast<std::size_t>(rows));
      for (long k = 0; k < rows; ++k) {
        y[static_cast<std::size_t>(k)] = positions(i, k);
        v[static_cast<std::size_t>(k)] = rates(i, k);
        a[static_cast<std::size_t>(k)] = accelerations(i, k);
      }
      m.table_.emplace_back(std::move(x), std::move(y), std::move(v), std::move(a));
    }
    return m;
  }

  Kind kind() const noexcept { return kind_; }
  double duration() const noexcept { return duration_; }
  int joints() const noexcept { return static_cast<int>(start_.size()); }

  /// theta, theta', theta'' at time t (t < 0: at rest at the start).
  Sample operator()(double t) const noexcept {
    if (kind_ == Kind::Table) {
      const double c = std::min(std::max(t, 0.0), duration_);
      Sample s{start_, start_, start_};
      for (std::size_t i = 0; i < table_.size(); ++i) {
        const auto j = static_cast<Eigen::Index>(i);
        s.position(j) = table_[i](c);
        s.velocity(j) = table_[i].prime(c);
        s.acceleration(j) = table_[i].double_prime(c);
      }
      return s;
    }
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
  std::vector<boost::math::interpolators::quintic_hermite<std::vector<double>>> table_;
};

namespace detail {
/// An arm whose joints follow `motion` (from `startTime`): the deflections' accelerations and
/// the joint torques (jointSpaceInverseDynamics) at any deflection state. The model both
/// integrators run (RK4 below, CVODE in joint_motion_cvode.hpp).
template <class ArmT, class Motion>
struct PrescribedJoints {
  const ArmT& arm;
  const Motion& motion;
  double startTime;

  /// Sets the joints of (q, qd) to the motion's at t; the result's acceleration is qdd.
  template <class Q, class V>
  JointSpaceInverseDynamics<ArmT> at(double t, Q& q, V& qd) const noexcept {
    const auto s = motion(t - startTime);
    q.head(arm.links()) = s.position;
    qd.head(arm.links()) = s.velocity;
    return jointSpaceInverseDynamics(arm, q, qd, s.acceleration);
  }
  template <class Q, class V, class A>
  void accelerations(double t, const Q& q, const V& qd, A& qdd) const noexcept {
    typename ArmT::Vector qs = q, qds = qd;
    qdd = at(t, qs, qds).acceleration;
  }
  template <class Recorder, class Q, class V>
  void record(Recorder& out, double t, const Q& q, const V& qd) const {
    typename ArmT::Vector qs = q, qds = qd;
    const auto id = at(t, qs, qds);
    out.record(arm, t, qs, qds, id.torque);
  }
};

/// Checks the sizes of a prescribed-motion run.
template <class ArmT, class Motion, class DerivedD, class DerivedV>
void checkJointMotion(const ArmT& arm, const Motion& motion,
                      const Eigen::MatrixBase<DerivedD>& delta0,
                      const Eigen::MatrixBase<DerivedV>& deltaDot0) {
  const long m = arm.coordinates() - arm.links();
  detail::requireSize("initial deflections", static_cast<long>(delta0.size()), m);
  detail::requireSize("initial deflection rates", static_cast<long>(deltaDot0.size()), m);
  detail::requireSize("joint_motion joints", motion.joints(), arm.links());
}
}  // namespace detail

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
  detail::checkJointMotion(arm, motion, delta0, deltaDot0);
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
  const detail::PrescribedJoints<ArmT, Motion> model{arm, motion, options.startTime};
  const auto accelerations = [&](double t, Vector& qs, Vector& qds) {
    const JointSpaceInverseDynamics<ArmT> id = model.at(t, qs, qds);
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
