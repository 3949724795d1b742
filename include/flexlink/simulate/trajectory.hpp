/// \file
/// Simulation outputs: samples of t, q, qd, u, tip position, link tip deflections y_i(l_i)
/// and energy; integrator statistics; the error raised when a run cannot go on.
#pragma once

#include <Eigen/Core>
#include <cstdio>
#include <string>
#include <vector>

#include "flexlink/arm/dynamics.hpp"
#include "flexlink/arm/kinematics.hpp"
#include "flexlink/core/exception.hpp"

namespace flexlink {

/// Counters of an integration run (CVODE's, or RK4's own).
struct IntegratorStats {
  long steps = 0;
  long rhsEvaluations = 0;  ///< including those spent on finite-difference Jacobians
  long jacobianEvaluations = 0;
  long errorTestFailures = 0;
  long nonlinearIterations = 0;
  double lastStep = 0.0;
};

/// A run of the time integration failed at `time()`; what was computed before is kept in
/// the Trajectory the caller passed.
class IntegrationError : public NumericalFailure {
 public:
  /// "<what> at t = <time> s<reason>", the time with 6 significant digits.
  IntegrationError(const std::string& what, double time, const std::string& reason = {})
      : NumericalFailure(what + " at t = " + formatTime(time) + " s" + reason), time_(time) {}
  double time() const noexcept { return time_; }

 private:
  static std::string formatTime(double t) {
    char text[32];
    std::snprintf(text, sizeof text, "%.6g", t);
    return text;
  }
  double time_;
};

/// Samples of a run on its output grid.
template <class ArmT>
struct Trajectory {
  using Vector = typename ArmT::Vector;
  using JointVector = typename ArmT::JointVector;
  std::vector<double> time;
  std::vector<Vector> q, qd;
  std::vector<JointVector> u;
  std::vector<Eigen::Vector2d> tip;
  std::vector<JointVector> tipDeflection;
  std::vector<double> energy;
  IntegratorStats stats;
  double wallSeconds = 0.0;

  std::size_t size() const noexcept { return time.size(); }
  void reserve(std::size_t n) {
    time.reserve(n);
    q.reserve(n);
    qd.reserve(n);
    u.reserve(n);
    tip.reserve(n);
    tipDeflection.reserve(n);
    energy.reserve(n);
  }
  void clear() {
    time.clear();
    q.clear();
    qd.clear();
    u.clear();
    tip.clear();
    tipDeflection.clear();
    energy.clear();
    stats = {};
  }
  /// Appends the sample at (t, q, qd) with input u (no allocation if reserved).
  template <class Q, class V, class U>
  void record(const ArmT& arm, double t, const Eigen::MatrixBase<Q>& qs,
              const Eigen::MatrixBase<V>& qds, const Eigen::MatrixBase<U>& us) {
    time.push_back(t);
    q.push_back(qs);
    qd.push_back(qds);
    u.push_back(us);
    tip.push_back(tipPosition(arm, qs));
    tipDeflection.push_back(tipDeflections(arm, qs));
    energy.push_back(totalEnergy(arm, qs, qds));
  }
  /// Largest |E(t) - E(0)| / |E(0)| over the run.
  double relativeEnergyDrift() const {
    double worst = 0.0;
    for (double e : energy) worst = std::max(worst, std::abs(e - energy.front()));
    return energy.empty() || energy.front() == 0.0 ? worst : worst / std::abs(energy.front());
  }
};

namespace detail {
template <class Vector>
bool allFinite(const Vector& v) noexcept {
  for (int i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v(i))) return false;
  }
  return true;
}
}  // namespace detail

}  // namespace flexlink
