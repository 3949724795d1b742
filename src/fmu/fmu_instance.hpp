// One instance of a flexlink FMU (FMI 2.0, Model Exchange and Co-Simulation): the arm of the
// FMU's resources/arm.yaml, its state x = (q, qd), inputs u and time, and FMI's state machine.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "flexlink/arm/derivatives.hpp"
#include "flexlink/flexlink.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "fmi2.hpp"
#include "fmu_engine.hpp"
#include "fmu_layout.hpp"

namespace flexlink::fmu {

/// FMI 2.0's states of an instance (section 4.2.4 and 3.2.3), and which calls each allows.
enum class Phase {
  Instantiated,
  Initialization,
  Event,
  Continuous,
  StepComplete,
  Terminated,
  Error
};

class Instance {
 public:
  /// Reads `resources`/arm.yaml (with the overrides of resources/overrides.txt) and checks the
  /// GUID against resources/guid.txt; throws flexlink::Error with the arm file's message.
  Instance(std::string name, fmi2Type type, const std::string& guid, const std::string& resources,
           const fmi2CallbackFunctions* callbacks, bool logging);

  fmi2Type type() const noexcept { return type_; }
  const std::string& name() const noexcept { return name_; }
  Phase phase = Phase::Instantiated;
  bool logging = false;

  /// Logs through the importer's logger (category "logError" for errors, "logAll" else).
  void log(fmi2Status status, const std::string& message) const noexcept;
  /// fmi2Error after logging `message`; the instance then refuses everything but free / reset
  /// when `fatal`.
  fmi2Status fail(const std::string& message) noexcept;
  /// Checks that `call` is allowed in the current phase, else logs and returns false.
  bool allowed(const char* call, std::initializer_list<Phase> phases) noexcept;

  fmi2Status getReal(const fmi2ValueReference vr[], std::size_t n, fmi2Real value[]) noexcept;
  fmi2Status setReal(const fmi2ValueReference vr[], std::size_t n, const fmi2Real value[]) noexcept;
  fmi2Status getInteger(const fmi2ValueReference vr[], std::size_t n, fmi2Integer value[]) noexcept;
  fmi2Status setInteger(const fmi2ValueReference vr[], std::size_t n,
                        const fmi2Integer value[]) noexcept;
  /// fmi2SetupExperiment's tolerance, when defined: CVODE's relative tolerance (Co-Simulation).
  fmi2Status setTolerance(double tolerance) noexcept;
  fmi2Status setTime(double t) noexcept;
  fmi2Status setStates(const fmi2Real x[], std::size_t n) noexcept;
  fmi2Status getStates(fmi2Real x[], std::size_t n) noexcept;
  fmi2Status getDerivatives(fmi2Real dx[], std::size_t n) noexcept;
  fmi2Status directionalDerivative(const fmi2ValueReference unknown[], std::size_t nu,
                                   const fmi2ValueReference known[], std::size_t nk,
                                   const fmi2Real dKnown[], fmi2Real dUnknown[]) noexcept;
  fmi2Status doStep(double t, double h) noexcept;
  /// Back to the state after instantiation (start values, time 0).
  void reset() noexcept;
  double time() const noexcept { return t_; }
  std::size_t states() const noexcept { return 2 * static_cast<std::size_t>(coordinates()); }
  /// The state's coordinates: the link model's, and the motor angles with elastic joints.
  int coordinates() const noexcept {
    return elastic_ ? elastic_->coordinates() : arm_.coordinates();
  }
  /// The arm type the derivatives and steps run on (fmu_engine.hpp).
  std::string engine() const { return engine_->name(); }

 private:
  bool evaluate() noexcept;  ///< qdd at (q, qd, u), once per change
  bool outputs(const Eigen::VectorXd& q, const Eigen::VectorXd& qd, Eigen::VectorXd& y) const;
  bool derivatives() noexcept;  ///< the Jacobians at (q, qd, u), once per change
  fmi2Status rk4Step(double h) noexcept;
  fmi2Status cvodeStep(double h) noexcept;
  /// Checks a Real parameter's value (fmi2SetReal); the message if it is refused.
  static std::string refusal(const Variable& v, double value);

  std::string name_;
  fmi2Type type_;
  const fmi2CallbackFunctions* callbacks_;
  DynamicArm arm_;  ///< names, outputs and Jacobians; the engine evaluates and steps
  /// with elastic joints (links[i].joint): the arm with them (names, outputs, Jacobians)
  std::optional<ElasticJointArm<DynamicArm>> elastic_;
  std::unique_ptr<Engine> engine_;
  Layout layout_;
  DerivativesData<DynamicArm> jacobians_;
  ForwardDynamicsDerivatives<ElasticJointArm<DynamicArm>> elasticJacobians_;
  Eigen::VectorXd q_, qd_, u_, qdd_, y_;
  /// directionalDerivative's scratch, sized at instantiation: the known directions, the
  /// derivatives' and the outputs' answers, the states either side of the outputs' difference
  Eigen::VectorXd dq_, dqd_, du_, dqdd_, dy_, plus_, minus_, qShifted_, qdShifted_;
  double t_ = 0.0;
  double parameters_[RealParameters] = {};  ///< rk4_step, cvode_rtol, ... (RealParameter)
  IntegratorKind integrator_ = IntegratorKind::Rk4;
  bool evaluated_ = false, differentiated_ = false;
  bool cvodeStarted_ = false;  ///< CVODE runs from the first doStep (its start state)
};

}  // namespace flexlink::fmu
