// An arm read from a file, ready to run: the file, the run-time-sized arm (every function), and
// for the sizes with a generated kernel the same arm as a fixed-size type, which the hot paths
// (batched forward dynamics and bias, scenario runs) dispatch to. Used by the Python module and
// the sweeps; free of Python.
#pragma once

#include <Eigen/Core>
#include <cstdio>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <type_traits>
#include <vector>

#include "flexlink/flexlink.hpp"
#include "flexlink/io/arm_file.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/joint_motion.hpp"
#include "flexlink/simulate/joint_motion_cvode.hpp"
#include "flexlink/simulate/rk4.hpp"

namespace flexlink::tools {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Rows of states in (e.g. a numpy array, not copied) and out.
using RowsIn = Eigen::Ref<const RowMatrix>;
using RowsOut = Eigen::Ref<RowMatrix>;
using Controller = std::function<Eigen::VectorXd(double, const Eigen::Ref<const Eigen::VectorXd>&,
                                                 const Eigen::Ref<const Eigen::VectorXd>&)>;

/// What to simulate: a scenario of the arm file with optional overrides (unset: the file's).
struct RunRequest {
  std::string scenario;    ///< "": the default scenario (free motion from rest if none)
  std::string integrator;  ///< "": the scenario's; "rk4" or "cvode"
  std::optional<double> dt, duration, outputStep, rtol, atol;
  std::optional<Eigen::VectorXd> q0, qd0;
  std::optional<bool> holdInput;  ///< RK4: input held over each step (default true)
  bool fixedSize = true;          ///< false: run on DynamicArm even if a fixed type exists
  Controller controller;          ///< set: u = controller(t, q, qd) replaces the torque
};

/// One output sample, computed on the arm type that ran (fixed or run-time sizes).
struct Sample {
  double t;
  Eigen::Ref<const Eigen::VectorXd> q, qd, u;
  Eigen::Ref<const Eigen::VectorXd> tipDeflection;  ///< y_i(l_i) of every link [m]
  Eigen::Vector2d tip;                              ///< tip position [m]
  double energy;                                    ///< total energy [J]
};

/// Where a run's samples go (RunResult, RunSummary, the CLI's writers), and how the run ended.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// Before the first sample: about how many will come.
  virtual void begin(std::size_t expectedSamples) { (void)expectedSamples; }
  /// May throw to end the run (e.g. an interrupt).
  virtual void sample(const Sample& s) = 0;
  /// Polled from inside the integration, at every 64th evaluation of the input or the joint
  /// motion (so also between samples far apart): false stops the run there, and `stopped` is
  /// then set (a signal; the place for a progress line on wall time). Must not throw.
  virtual bool keepRunning(double t) noexcept {
    (void)t;
    return true;
  }

  IntegratorStats stats;
  /// max over the samples and links of |y_i(l_i)| / l_i, its link and time (validityWarning).
  double peakRelativeDeflection = 0.0, peakRelativeTime = 0.0;
  int peakLink = -1;
  bool stopped = false;  ///< keepRunning said false: the run ended early, failure is empty
  double wallSeconds = 0.0;
  std::string failure;  ///< empty: the run completed
  double failureTime = 0.0;
  std::string integrator, scenario, fixedSize;
};

/// Samples of a run as flat row-major arrays (the Python trajectory).
class RunResult : public SampleSink {
 public:
  int links = 0, coordinates = 0;
  std::vector<double> time, q, qd, u, tip, tipDeflection, energy;
  /// keepRunning (e.g. Python's signal check): false stops the run; must not throw.
  std::function<bool()> poll;

  bool keepRunning(double) noexcept override { return !poll || poll(); }
  void begin(std::size_t n) override {
    time.clear(), q.clear(), qd.clear(), u.clear(), tip.clear(), tipDeflection.clear();
    energy.clear();
    time.reserve(n), energy.reserve(n);
    q.reserve(n * static_cast<std::size_t>(coordinates));
    qd.reserve(n * static_cast<std::size_t>(coordinates));
    u.reserve(n * static_cast<std::size_t>(links));
    tipDeflection.reserve(n * static_cast<std::size_t>(links));
    tip.reserve(2 * n);
  }
  void sample(const Sample& s) override {
    time.push_back(s.t);
    append(q, s.q);
    append(qd, s.qd);
    append(u, s.u);
    append(tip, s.tip);
    append(tipDeflection, s.tipDeflection);
    energy.push_back(s.energy);
  }

 private:
  template <class D>
  static void append(std::vector<double>& to, const Eigen::MatrixBase<D>& v) {
    for (Eigen::Index i = 0; i < v.size(); ++i) to.push_back(v(i));
  }
};

/// What a sweep keeps of a run (docs/cli.md "Sweeps"): the peak and settling of the link tip
/// deflections, the final state, the energy change; no samples (the settling time from a
/// staircase of later maxima).
class RunSummary : public SampleSink {
 public:
  static constexpr double settleBand = 0.05;  ///< of the peak tip deflection
  /// keepRunning: false stops the run (a sweep's interrupt); must not throw.
  std::function<bool()> poll;
  bool keepRunning(double) noexcept override { return !poll || poll(); }

  std::size_t samples = 0;
  double peakTipDeflection = 0.0;  ///< max over samples and links of |y_i(l_i)| [m]
  double endTime = 0.0;
  Eigen::VectorXd finalQ, finalQd;
  Eigen::Vector2d finalTip = Eigen::Vector2d::Zero();
  double firstEnergy = 0.0, energyChange = 0.0;  ///< max |E - E(0)| [J]

  void sample(const Sample& s) override {
    const double y = s.tipDeflection.size() ? s.tipDeflection.cwiseAbs().maxCoeff() : 0.0;
    if (samples == 0) firstEnergy = s.energy;
    energyChange = std::max(energyChange, std::abs(s.energy - firstEnergy));
    peakTipDeflection = std::max(peakTipDeflection, y);
    while (!staircase_.empty() && staircase_.back().second <= y) staircase_.pop_back();
    staircase_.emplace_back(s.t, y);
    finalQ = s.q;
    finalQd = s.qd;
    finalTip = s.tip;
    endTime = s.t;
    ++samples;
  }
  /// The time after which every tip deflection stays within settleBand x the peak (the first
  /// sample's time if the arm never deflects; the last one's if it has not settled by then).
  double settlingTime() const {
    double last = staircase_.empty() ? 0.0 : staircase_.front().first;
    for (const auto& [t, y] : staircase_)
      if (y > settleBand * peakTipDeflection) last = t;
    return last;
  }

 private:
  /// Samples whose deflection exceeds every later one's, in time order (decreasing y).
  std::vector<std::pair<double, double>> staircase_;
};

namespace runner {

/// True for an arm with elastic joints (ElasticJointArm).
template <class ArmT>
struct IsElasticJointArm : std::false_type {};
template <class LinkArm>
struct IsElasticJointArm<ElasticJointArm<LinkArm>> : std::true_type {};

/// A scenario after the request's overrides, checked like the CLI's.
inline Scenario resolveScenario(const ArmFile& file, int links, int coordinates,
                                const RunRequest& r) {
  Scenario s;
  if (!file.scenarios.empty() || !r.scenario.empty()) {
    s = file.scenario(r.scenario);
  } else {  // an arm without scenarios: free motion from rest
    s.name = "free";
    s.q0 = Eigen::VectorXd::Zero(coordinates);
    s.qd0 = Eigen::VectorXd::Zero(coordinates);
  }
  if (r.integrator == "rk4") {
    s.integrator = Scenario::Integrator::Rk4;
  } else if (r.integrator == "cvode") {
    s.integrator = Scenario::Integrator::Cvode;
  } else if (!r.integrator.empty()) {
    throw InvalidParameter("integrator: expected 'rk4' or 'cvode', got '" + r.integrator + "'");
  }
  const bool rk4 = s.integrator == Scenario::Integrator::Rk4;
  if (r.dt && !rk4) throw InvalidParameter("dt: the RK4 step; this run integrates with cvode");
  if ((r.rtol || r.atol) && rk4)
    throw InvalidParameter("rtol / atol: CVODE tolerances; this run integrates with rk4");
  if (s.motion && r.controller)
    throw InvalidParameter("scenario " + s.name + ": a joint_motion scenario takes no controller");
  if (r.dt) s.step = *r.dt;
  if (r.duration) s.duration = *r.duration;
  if (r.outputStep) s.outputStep = *r.outputStep;
  // (the arm file's and the CLI's bounds: FileLimits)
  const auto within = [](const char* name, double v, double low, double high) {
    if (!(v >= low && v <= high))
      throw InvalidParameter(std::string(name) + " = " + flexlink::detail::formatValue(v) +
                             ": expected a number in [" + formatLimit(low) + ", " +
                             formatLimit(high) + "] (docs/cli.md: limits of arm files)");
    return v;
  };
  if (r.rtol)
    s.cvode.relativeTolerance =
        within("rtol", *r.rtol, FileLimits::minRelativeTolerance, FileLimits::maxRelativeTolerance);
  if (r.atol)
    s.cvode.absoluteTolerance =
        within("atol", *r.atol, FileLimits::minAbsoluteTolerance, FileLimits::maxAbsoluteTolerance);
  if (r.q0) {
    flexlink::detail::requireSize("q0", static_cast<long>(r.q0->size()), coordinates);
    s.q0 = *r.q0;
  }
  if (r.qd0) {
    flexlink::detail::requireSize("qd0", static_cast<long>(r.qd0->size()), coordinates);
    s.qd0 = *r.qd0;
  }
  for (int k = 0; k < coordinates; ++k) {
    flexlink::detail::requireFinite("q0[" + std::to_string(k) + "]", s.q0(k));
    flexlink::detail::requireFinite("qd0[" + std::to_string(k) + "]", s.qd0(k));
  }
  if (s.motion) {
    const auto start = (*s.motion)(0.0);
    for (int i = 0; i < links; ++i) {
      if (s.q0(i) != start.position(i) || s.qd0(i) != start.velocity(i))
        throw InvalidParameter(
            "scenario " + s.name +
            ": with joint_motion the joints start at the motion's position and rate at t = 0 (q[" +
            std::to_string(i) + "] = " + flexlink::detail::formatValue(start.position(i)) +
            ", qd[" + std::to_string(i) +
            "] = " + flexlink::detail::formatValue(start.velocity(i)) + "); give the deflections");
    }
  }
  checkScenarioTimes(s, "scenario " + s.name);
  return s;
}

/// The integrators' recorder (clear / reserve / record / stats / wallSeconds) over a SampleSink:
/// each sample's tip, deflections and energy computed on the arm type that runs.
template <class ArmT>
class SinkRecorder {
 public:
  explicit SinkRecorder(SampleSink& sink)
      : stats(sink.stats), wallSeconds(sink.wallSeconds), sink_(sink) {}
  IntegratorStats& stats;
  double& wallSeconds;
  void clear() {
    stats = {};
    sink_.peakRelativeDeflection = sink_.peakRelativeTime = 0.0;
    sink_.peakLink = -1;
  }
  void reserve(std::size_t n) { sink_.begin(n); }
  template <class Q, class V, class U>
  void record(const ArmT& arm, double t, const Eigen::MatrixBase<Q>& q,
              const Eigen::MatrixBase<V>& qd, const Eigen::MatrixBase<U>& u) {
    const typename ArmT::Vector qs = q, qds = qd;
    const typename ArmT::JointVector us = u, y = tipDeflections(arm, qs);
    for (int i = 0; i < arm.links(); ++i) {
      const double relative = std::abs(y(i)) / arm.link(i).length;
      if (arm.modes(i) > 0 && (sink_.peakLink < 0 || relative > sink_.peakRelativeDeflection)) {
        sink_.peakRelativeDeflection = relative;
        sink_.peakRelativeTime = t;
        sink_.peakLink = i;
      }
    }
    sink_.sample({t, qs, qds, us, y, tipPosition(arm, qs), totalEnergy(arm, qs, qds)});
  }

 private:
  SampleSink& sink_;
};

/// A joint motion that stops the run when `running(t)` is false (NaN accelerations: the
/// integrators end on the non-finite state).
template <class Running>
struct PolledMotion {
  const JointMotion<Eigen::Dynamic>& motion;
  const Running& running;
  int joints() const noexcept { return motion.joints(); }
  double duration() const noexcept { return motion.duration(); }
  JointMotion<Eigen::Dynamic>::Sample operator()(double t) const noexcept {
    JointMotion<Eigen::Dynamic>::Sample s = motion(t);
    if (!running(t)) s.acceleration.setConstant(std::numeric_limits<double>::quiet_NaN());
    return s;
  }
};

/// Runs scenario `s` on `arm` into `sink`; an IntegrationError ends it with sink.failure set,
/// sink.keepRunning saying false with sink.stopped set.
template <class ArmT>
void runScenario(const ArmT& arm, const Scenario& s, const RunRequest& r, SampleSink& sink) {
  SinkRecorder<ArmT> out(sink);
  const int n = arm.links(), N = arm.coordinates();
  const bool rk4 = s.integrator == Scenario::Integrator::Rk4;
  sink.integrator = rk4 ? "rk4" : "cvode";
  sink.scenario = s.name;
  const TorqueProfile<Eigen::Dynamic> torque =
      s.torque ? *s.torque : TorqueProfile<Eigen::Dynamic>::constant(Eigen::VectorXd::Zero(n));
  using JointVector = typename ArmT::JointVector;
  Rk4Options rk4Options = s.rk4Options();
  if (r.holdInput) rk4Options.holdInput = *r.holdInput;
  sink.stopped = false;
  unsigned polls = 0;
  const auto running = [&](double t) noexcept {
    if (!sink.stopped && (++polls & 63u) == 0 && !sink.keepRunning(t)) sink.stopped = true;
    return !sink.stopped;
  };
  try {
    if (s.motion) {
      // JointMotion has run-time sizes: prescribed joint motion runs on DynamicArm only
      if constexpr (ArmT::Traits::links == Eigen::Dynamic && !IsElasticJointArm<ArmT>::value) {
        const PolledMotion<decltype(running)> motion{*s.motion, running};
        if (rk4) {
          simulateJointMotion(arm, motion, s.q0.tail(N - n), s.qd0.tail(N - n), rk4Options, out);
        } else {
          simulateJointMotionCvode(arm, motion, s.q0.tail(N - n), s.qd0.tail(N - n),
                                   s.cvodeOptions(), out);
        }
      } else
        throw InvalidParameter("joint_motion runs on run-time sizes and rigid joints");
    } else {
      // One input type for every kind (each integrator is instantiated once per arm type): a
      // Python controller, the scenario's controller block, or its torque profile.
      const ControllerBlock* block = s.controller ? &*s.controller : nullptr;
      JointVector target, kp, kd;
      if (block) target = block->target, kp = block->kp, kd = block->kd;
      const bool pd = block && block->kind == ControllerBlock::Kind::Pd;
      const auto input = [&](double t, const auto& q, const auto& qd) -> JointVector {
        if (!running(t)) return JointVector::Constant(n, std::numeric_limits<double>::quiet_NaN());
        if (r.controller) return r.controller(t, q, qd);
        if (!block) return torque(t);
        if constexpr (IsElasticJointArm<ArmT>::value) {
          // on the motors, in link-side units: the gear output theta_m / r to the target, the
          // joint-side torque divided by r (ControllerBlock)
          const auto& ratio = arm.gearRatio();
          const JointVector output = q.tail(n).cwiseQuotient(ratio);
          const JointVector rate = qd.tail(n).cwiseQuotient(ratio);
          return (kp.cwiseProduct(target - output) - kd.cwiseProduct(rate)).cwiseQuotient(ratio);
        } else {
          const JointVector law = kp.cwiseProduct(target - q.head(n)) - kd.cwiseProduct(qd.head(n));
          return pd ? law : JointVector(jointSpaceInverseDynamics(arm, q, qd, law).torque);
        }
      };
      // a controller block is a continuous-time law: every RK4 stage, unless asked otherwise
      if (block && !r.controller) rk4Options.holdInput = r.holdInput.value_or(false);
      const bool profile = !r.controller && !block;
      if (rk4)
        simulateRk4(arm, s.q0, s.qd0, input, rk4Options, out);
      else
        simulateCvode(arm, s.q0, s.qd0, input, s.cvodeOptions(), out,
                      profile ? torque.discontinuities() : std::vector<double>{});
    }
  } catch (const IntegrationError& e) {
    sink.failure = sink.stopped ? "" : e.what();
    sink.failureTime = e.time();
  }
}

/// The largest relative tip deflection max_i |y_i(l_i)| / l_i a run of `model` may reach before
/// it is said to be outside the model (docs/models.md "Where each model holds"), from the
/// models' errors against the finite-segment reference on the paper's arm: Fig. 9 at 0.2 N m
/// peaks at 0.18, where the first-order model's tip is 14.6 mm off and the nonlinear one's
/// 2.8 mm; at 1.0 N m it peaks at 0.72, where the nonlinear model is 0.12 m off. The
/// geometrically exact model has no such limit.
inline double deflectionLimit(ArmModel model) noexcept {
  switch (model) {
    case ArmModel::FirstOrder:
      return 0.2;
    case ArmModel::Nonlinear:
      return 0.3;
    default:
      return std::numeric_limits<double>::infinity();
  }
}

/// "" or what a run that went beyond deflectionLimit reached, and the model to use instead.
inline std::string validityWarning(ArmModel model, const SampleSink& run) {
  const double limit = deflectionLimit(model);
  if (run.peakLink < 0 || !(run.peakRelativeDeflection > limit)) return "";
  const auto format = [](double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", v);
    return std::string(text);
  };
  const bool nonlinearFits = model == ArmModel::FirstOrder &&
                             run.peakRelativeDeflection <= deflectionLimit(ArmModel::Nonlinear);
  return "outside the " + std::string(modelName(model)) + " model: the tip deflection of link " +
         std::to_string(run.peakLink + 1) + " reached " + format(run.peakRelativeDeflection) +
         " of its length at t = " + format(run.peakRelativeTime) + " s, beyond the model's " +
         format(limit) + " (docs/models.md: where each model holds); try model: " +
         (nonlinearFits ? "nonlinear" : "geometrically_exact");
}

/// Row r of a row-broadcast argument (a single row serves every r).
inline auto row(const RowsIn& m, Eigen::Index r) {
  return m.row(m.rows() == 1 ? 0 : r).transpose();
}

/// Forward dynamics / bias row by row; a B(q) that is not positive definite gives a NaN row.
template <class ArmT>
void forwardDynamicsRows(const ArmT& arm, const RowsIn& Q, const RowsIn& V, const RowsIn& U,
                         RowsOut out) noexcept {
  typename ArmT::Vector q(arm.coordinates()), qd(arm.coordinates()), qdd(arm.coordinates());
  typename ArmT::JointVector u(arm.links());
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    q = row(Q, r);
    qd = row(V, r);
    u = row(U, r);
    if (!forwardDynamics(arm, q, qd, u, qdd)) qdd.setConstant(std::nan(""));
    out.row(r) = qdd.transpose();
  }
}
template <class ArmT>
void biasRows(const ArmT& arm, const RowsIn& Q, const RowsIn& V, RowsOut out) noexcept {
  typename ArmT::Vector q(arm.coordinates()), qd(arm.coordinates());
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    q = row(Q, r);
    qd = row(V, r);
    out.row(r) = bias(arm, q, qd).transpose();
  }
}

/// Forward dynamics of an arm with elastic joints row by row (NaN rows where B(q) is not
/// positive definite).
template <class LinkArm>
void forwardDynamicsRows(const ElasticJointArm<LinkArm>& arm, const RowsIn& Q, const RowsIn& V,
                         const RowsIn& U, RowsOut out) noexcept {
  using ArmT = ElasticJointArm<LinkArm>;
  ArmData<ArmT, plan::Automatic> data(arm);
  typename ArmT::Vector q(arm.coordinates()), qd(arm.coordinates());
  typename ArmT::JointVector u(arm.links());
  for (Eigen::Index r = 0; r < out.rows(); ++r) {
    q = row(Q, r);
    qd = row(V, r);
    u = row(U, r);
    forwardDynamics(arm, data, q, qd, u);
    out.row(r) = data.qdd.transpose();
  }
}

/// The hot paths on one fixed-size arm type.
class FixedPath {
 public:
  virtual ~FixedPath() = default;
  virtual std::string name() const = 0;
  virtual void forwardDynamicsRows(const RowsIn& Q, const RowsIn& V, const RowsIn& U,
                                   RowsOut out) const noexcept = 0;
  virtual void biasRows(const RowsIn& Q, const RowsIn& V, RowsOut out) const noexcept = 0;
  virtual void run(const Scenario& s, const RunRequest& r, SampleSink& out) const = 0;
};

/// The fixed-size path for the arm's sizes, or null if none is compiled for them (the list is in
/// loaded_arm.cpp: every size with a generated kernel, 1x1..1x5, 2x1..2x5, 3x1..3x3, unless the
/// build has FLEXLINK_RUNNER_ALL_SIZES=OFF).
std::unique_ptr<FixedPath> makeFixedPath(const ArmParameters& p);

/// What `flexlink eval` prints of a state: B(q), h(q, qd), the tip position and the energy.
struct StateTerms {
  Eigen::MatrixXd B;
  Eigen::VectorXd h;
  Eigen::Vector2d tip;
  double energy;
};
StateTerms stateTerms(const DynamicArm& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd);

/// The holding equilibrium at joint angles theta and the arm-level modes there with the joints
/// clamped, and free if `withFree` (`flexlink modes --arm-at`, the sweeps' frequencies).
struct HeldModes {
  StaticEquilibrium<DynamicArm> equilibrium;
  ArmModes clamped, free;
};
HeldModes heldModes(const DynamicArm& arm, const Eigen::VectorXd& theta, bool withFree);

inline bool sameDamping(const Damping& a, const Damping& b) {
  return a.joint == b.joint && a.structural == b.structural && a.value == b.value;
}

}  // namespace runner

class LoadedArm {
 public:
  /// The arm of an arm file, with the damping of `scenario` (default: the file's default
  /// scenario), refused with a located InputError if it is ill-conditioned (as the CLI does).
  /// `overrides`: (key path, YAML value) pairs applied before the file is read.
  static std::shared_ptr<LoadedArm> fromFile(const std::string& path, bool fixedSize,
                                             const std::string& scenario,
                                             const std::vector<Override>& overrides) {
    return std::make_shared<LoadedArm>(readArmFile(path, overrides), fixedSize, scenario);
  }
  static std::shared_ptr<LoadedArm> fromText(const std::string& text, const std::string& name,
                                             bool fixedSize, const std::string& scenario,
                                             const std::vector<Override>& overrides) {
    return std::make_shared<LoadedArm>(readArmText(text, name, overrides), fixedSize, scenario);
  }

  LoadedArm(ArmFile file, bool fixedSize, const std::string& scenario);

  const ArmFile& file() const noexcept { return file_; }
  /// The link model (with rigid joints); for an arm with elastic joints, elastic() has them.
  const DynamicArm& dynamic() const noexcept { return dynamic_; }
  /// The arm with its elastic joints and motors, or null if its joints are rigid.
  const ElasticJointArm<DynamicArm>* elastic() const noexcept {
    return elastic_ ? &*elastic_ : nullptr;
  }
  int links() const noexcept { return dynamic_.links(); }
  /// The state's coordinates: the link model's N, and the n motor angles with elastic joints.
  int coordinates() const noexcept {
    return elastic_ ? elastic_->coordinates() : dynamic_.coordinates();
  }
  int linkCoordinates() const noexcept { return dynamic_.coordinates(); }
  /// The link model's columns of rows of states (the drawing of a run: no motor angles).
  Eigen::MatrixXd linkColumns(const Eigen::MatrixXd& states) const {
    return states.leftCols(linkCoordinates());
  }
  std::vector<int> modes() const {
    std::vector<int> m;
    for (int i = 0; i < links(); ++i) m.push_back(dynamic_.modes(i));
    return m;
  }
  std::string modelName() const { return flexlink::modelName(dynamic_.model()); }
  std::vector<std::string> coordinateNames() const {
    std::vector<std::string> names;
    for (int k = 0; k < coordinates(); ++k)
      names.push_back(elastic_ ? coordinateName(*elastic_, k) : coordinateName(dynamic_, k));
    return names;
  }
  /// The fixed-size type the hot paths use ("" if none).
  std::string fixedSizeName() const { return fixed_ ? fixed_->name() : std::string(); }

  /// The same arm with the damping of scenario `name`.
  std::shared_ptr<LoadedArm> withScenarioDamping(const std::string& name) const {
    return std::make_shared<LoadedArm>(file_, fixedSizeAllowed_, name);
  }

  void checkPoint(int link, double x) const {
    if (link < 0 || link >= links())
      throw InvalidParameter("link = " + std::to_string(link) + ": expected 0.." +
                             std::to_string(links() - 1));
    const double l = dynamic_.link(link).length;
    if (!(x >= 0.0 && x <= l))
      throw InvalidParameter("x = " + flexlink::detail::formatValue(x) +
                             ": expected 0..l = " + flexlink::detail::formatValue(l) + " m");
  }

  // Out of line (loaded_arm.cpp): the run-time-size paths are compiled in one unit, not in each
  // command's and the Python module's.
  void forwardDynamicsRows(const RowsIn& Q, const RowsIn& V, const RowsIn& U,
                           RowsOut out) const noexcept;
  void biasRows(const RowsIn& Q, const RowsIn& V, RowsOut out) const noexcept;

  /// Runs a scenario (with the scenario's damping) into `sink`; a failure of the run is reported
  /// in sink.failure, a bad request thrown (InvalidParameter, InputError).
  void run(const RunRequest& r, SampleSink& sink) const;
  /// The run's samples as arrays.
  RunResult simulate(const RunRequest& r, std::function<bool()> poll = {}) const {
    RunResult out;
    out.links = links();
    out.coordinates = coordinates();
    out.poll = std::move(poll);
    run(r, out);
    return out;
  }
  /// The run's summary (for sweeps).
  RunSummary summarize(const RunRequest& r, std::function<bool()> poll = {}) const {
    RunSummary out;
    out.poll = std::move(poll);
    run(r, out);
    return out;
  }

  /// The run-time-sized arm of a file with `damping`, refused (InputError, located) if its setup
  /// fails or it is numerically ill-conditioned (conditioning.hpp).
  static DynamicArm build(const ArmFile& file, const Damping& damping);

 private:
  ArmFile file_;
  Damping damping_;
  bool fixedSizeAllowed_;
  DynamicArm dynamic_;
  std::optional<ElasticJointArm<DynamicArm>> elastic_;
  std::unique_ptr<runner::FixedPath> fixed_;
};

}  // namespace flexlink::tools
