/// \file
/// Joint torque inputs u(t) and controllers u = f(t, q, qd) for the simulators.
/// An input is any callable `u(t, q, qd)` returning the joint-torque vector (n entries).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "flexlink/core/exception.hpp"

namespace flexlink {

/// Open-loop torque profiles: constant, piecewise constant (table), bang-bang, sinusoid.
/// \tparam Links number of joints n, or Eigen::Dynamic
template <int Links>
class TorqueProfile {
 public:
  using JointVector = Eigen::Matrix<double, Links, 1>;
  enum class Kind { Constant, Table, BangBang, Sinusoid };
  /// Between the times of a table: the last value held, or linear interpolation.
  enum class Interpolation { Hold, Linear };

  /// u(t) = value.
  static TorqueProfile constant(const JointVector& value) {
    TorqueProfile p(Kind::Constant, value);
    p.checkFinite(value, "torque.value");
    return p;
  }
  /// A table of samples, times strictly increasing: zero before times[0], values.back() after
  /// the last time; in between u = values[k] on [times[k], times[k+1]) (Hold, zero-order hold)
  /// or the straight line from values[k] to values[k+1] (Linear).
  static TorqueProfile table(const std::vector<double>& times,
                             const std::vector<JointVector>& values,
                             Interpolation interpolation = Interpolation::Hold) {
    if (times.empty() || times.size() != values.size()) {
      throw InvalidParameter("torque.table: need as many times as values, got " +
                             std::to_string(times.size()) + " times and " +
                             std::to_string(values.size()) + " values");
    }
    for (std::size_t k = 0; k < times.size(); ++k) {
      detail::requireFinite("torque.table.times[" + std::to_string(k) + "]", times[k]);
      if (k > 0 && !(times[k] > times[k - 1])) {
        throw InvalidParameter("torque.table.times must increase strictly, got " +
                               detail::formatValue(times[k]) + " after " +
                               detail::formatValue(times[k - 1]));
      }
    }
    TorqueProfile p(Kind::Table, values.front());
    for (std::size_t k = 0; k < values.size(); ++k)
      p.checkFinite(values[k], "torque.table.values[" + std::to_string(k) + "]");
    p.times_ = times;
    p.values_ = values;
    p.interpolation_ = interpolation;
    return p;
  }
  /// Bang-bang: +amplitude on [0, switchTime), -amplitude on [switchTime, stopTime), then 0
  /// (the paper's Figs. 9-10 use 0.2 N m on both joints; the switching time is not given).
  static TorqueProfile bangBang(const JointVector& amplitude, double switchTime, double stopTime) {
    detail::requireNonNegative("torque.switch_time", switchTime);
    if (!(stopTime >= switchTime) || !std::isfinite(stopTime)) {
      throw InvalidParameter("torque.stop_time must be finite and >= switch_time, got " +
                             detail::formatValue(stopTime));
    }
    TorqueProfile p(Kind::BangBang, amplitude);
    p.checkFinite(amplitude, "torque.amplitude");
    p.switchTime_ = switchTime;
    p.stopTime_ = stopTime;
    return p;
  }
  /// u = offset + amplitude sin(2 pi f t + phase).
  static TorqueProfile sinusoid(const JointVector& amplitude, double frequencyHz, double phase,
                                const JointVector& offset) {
    detail::requireNonNegative("torque.frequency", frequencyHz);
    detail::requireFinite("torque.phase", phase);
    TorqueProfile p(Kind::Sinusoid, amplitude);
    p.checkFinite(amplitude, "torque.amplitude");
    p.checkFinite(offset, "torque.offset");
    p.frequency_ = frequencyHz;
    p.phase_ = phase;
    p.offset_ = offset;
    return p;
  }

  Kind kind() const noexcept { return kind_; }
  Interpolation interpolation() const noexcept { return interpolation_; }
  int size() const noexcept { return static_cast<int>(value_.size()); }

  /// u(t); noexcept and allocation-free for fixed sizes.
  JointVector operator()(double t) const noexcept {
    switch (kind_) {
      case Kind::Constant:
        return value_;
      case Kind::Table: {
        if (t < times_.front()) return JointVector::Zero(value_.size());
        const auto it = std::upper_bound(times_.begin(), times_.end(), t);
        const auto k = static_cast<std::size_t>(it - times_.begin() - 1);
        if (interpolation_ == Interpolation::Hold || k + 1 == times_.size()) return values_[k];
        const double s = (t - times_[k]) / (times_[k + 1] - times_[k]);
        return values_[k] + s * (values_[k + 1] - values_[k]);
      }
      case Kind::BangBang:
        if (t < 0.0 || t >= stopTime_) return JointVector::Zero(value_.size());
        return t < switchTime_ ? value_ : JointVector(-value_);
      case Kind::Sinusoid:
        return offset_ + value_ * std::sin(2.0 * M_PI * frequency_ * t + phase_);
    }
    return value_;
  }
  /// The controller form u(t, q, qd) used by the integrators.
  template <class Q, class V>
  JointVector operator()(double t, const Q&, const V&) const noexcept {
    return (*this)(t);
  }
  /// Times where u jumps or kinks (for integrators that should not step over them).
  std::vector<double> discontinuities() const {
    if (kind_ == Kind::Table) return times_;
    if (kind_ == Kind::BangBang) return {0.0, switchTime_, stopTime_};
    return {};
  }

 private:
  TorqueProfile(Kind kind, const JointVector& value)
      : kind_(kind), value_(value), offset_(JointVector::Zero(value.size())) {}
  void checkFinite(const JointVector& v, const std::string& name) const {
    for (int i = 0; i < v.size(); ++i)
      detail::requireFinite(name + "[" + std::to_string(i) + "]", v(i));
  }

  Kind kind_;
  Interpolation interpolation_ = Interpolation::Hold;
  JointVector value_;
  JointVector offset_;
  std::vector<double> times_;
  std::vector<JointVector> values_;
  double switchTime_ = 0.0, stopTime_ = 0.0, frequency_ = 0.0, phase_ = 0.0;
};

/// No input: u = 0 (free evolution).
template <int Links>
struct ZeroTorque {
  int links = Links;
  template <class Q, class V>
  Eigen::Matrix<double, Links, 1> operator()(double, const Q&, const V&) const noexcept {
    return Eigen::Matrix<double, Links, 1>::Zero(links);
  }
};

}  // namespace flexlink
