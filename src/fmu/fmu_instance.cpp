// One instance of a flexlink FMU (fmu_instance.hpp).
#include "fmu_instance.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "flexlink/arm/conditioning.hpp"
#include "flexlink/io/arm_file.hpp"

namespace flexlink::fmu {

namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the FMU's resource");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// The resolved arm: the file's parameters with its default scenario's damping, refused if
/// ill-conditioned (as the CLI refuses it).
DynamicArm armOf(const tools::ArmFile& file) {
  ArmParameters p = file.arm;
  if (!file.scenarios.empty()) p.damping = file.scenario("").damping;
  try {
    DynamicArm arm(p);
    requireWellConditioned(arm);
    return arm;
  } catch (const Error& e) {
    throw tools::InputError(file.located(e.what()));
  }
}

tools::ArmFile readResources(const std::string& resources) {
  std::vector<tools::Override> overrides;
  std::istringstream lines(readText(resources + "/overrides.txt"));
  std::string line;
  while (std::getline(lines, line))
    if (!line.empty()) overrides.push_back(tools::parseOverride(line));
  return tools::readArmFile(resources + "/arm.yaml", overrides);
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

Instance::Instance(std::string name, fmi2Type type, const std::string& guid,
                   const std::string& resources, const fmi2CallbackFunctions* callbacks,
                   bool loggingOn)
    : logging(loggingOn),
      name_(std::move(name)),
      type_(type),
      callbacks_(callbacks),
      arm_(armOf(readResources(resources))),
      elastic_(arm_.parameters().links.front().joint
                   ? std::optional<ElasticJointArm<DynamicArm>>(arm_.parameters())
                   : std::nullopt),
      engine_(makeEngine(arm_.parameters())),
      layout_(makeLayout(arm_.links(),
                         [&] {
                           std::vector<std::string> names;
                           for (int k = 0; k < coordinates(); ++k)
                             names.push_back(elastic_ ? coordinateName(*elastic_, k)
                                                      : coordinateName(arm_, k));
                           return names;
                         }())),
      jacobians_(arm_) {
  const std::string expected = trimmed(readText(resources + "/guid.txt"));
  if (guid != expected)
    throw Error("fmuGUID " + guid + " is not this FMU's " + expected +
                " (modelDescription.xml and resources/ differ)");
  reset();
}

void Instance::reset() noexcept {
  const int N = coordinates();
  q_.setZero(N);
  qd_.setZero(N);
  qdd_.setZero(N);
  u_.setZero(arm_.links());
  y_.setZero(layout_.outputs());
  for (Eigen::VectorXd* v : {&dq_, &dqd_, &dqdd_, &qShifted_, &qdShifted_}) v->setZero(N);
  du_.setZero(arm_.links());
  for (Eigen::VectorXd* v : {&dy_, &plus_, &minus_}) v->setZero(layout_.outputs());
  t_ = 0.0;
  parameters_[Rk4Step] = 1e-3;
  parameters_[CvodeRtol] = 1e-8;
  parameters_[CvodeAtol] = 1e-10;
  parameters_[CvodeMaxStep] = 0.0;
  integrator_ = IntegratorKind::Rk4;
  evaluated_ = differentiated_ = cvodeStarted_ = false;
  phase = Phase::Instantiated;
}

void Instance::log(fmi2Status status, const std::string& message) const noexcept {
  if (!callbacks_ || !callbacks_->logger) return;
  if (!logging && status < fmi2Warning) return;
  const char* category = status >= fmi2Error ? "logError" : "logAll";
  callbacks_->logger(callbacks_->componentEnvironment, name_.c_str(), status, category, "%s",
                     message.c_str());
}

fmi2Status Instance::fail(const std::string& message) noexcept {
  log(fmi2Error, message);
  return fmi2Error;
}

bool Instance::allowed(const char* call, std::initializer_list<Phase> phases) noexcept {
  for (Phase p : phases)
    if (p == phase) return true;
  static const char* const names[] = {
      "instantiated",  "initialization mode", "event mode", "continuous-time mode",
      "step complete", "terminated",          "error"};
  log(fmi2Error, std::string(call) + ": not allowed in " + names[static_cast<int>(phase)] +
                     " (FMI 2.0's state machine)");
  return false;
}

bool Instance::evaluate() noexcept {
  if (evaluated_) return true;
  if (!engine_->accelerations(q_.data(), qd_.data(), u_.data(), qdd_.data())) {
    log(fmi2Error, "B(q) is not positive definite at t = " + std::to_string(t_) + " s" +
                       flexlink::detail::indefiniteInertiaReason(arm_) +
                       " (the state is outside the arm's model)");
    return false;
  }
  evaluated_ = true;
  return true;
}

bool Instance::derivatives() noexcept {
  if (differentiated_) return true;
  bool ok = false;
  if (elastic_) {
    try {  // (run-time sizes: the elastic arm's derivatives allocate)
      ok = forwardDynamicsDerivatives(*elastic_, q_, qd_, u_, elasticJacobians_);
    } catch (const std::exception& e) {
      log(fmi2Error, std::string("directional derivative: ") + e.what());
      return false;
    }
  } else {
    ok = forwardDynamicsDerivatives(arm_, jacobians_, q_, qd_, u_);
  }
  if (!ok) {
    log(fmi2Error, "directional derivative: B(q) is not positive definite at t = " +
                       std::to_string(t_) + " s");
    return false;
  }
  differentiated_ = true;
  return true;
}

bool Instance::outputs(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                       Eigen::VectorXd& y) const {
  const int n = arm_.links();
  y.resize(layout_.outputs());
  const int N = arm_.coordinates();
  y.head<2>() = tipPosition(arm_, q.head(N));
  y.segment(2, n) = tipDeflections(arm_, q.head(N));
  y(2 + n) = elastic_ ? totalEnergy(*elastic_, q, qd) : totalEnergy(arm_, q, qd);
  return y.allFinite();
}

fmi2Status Instance::getReal(const fmi2ValueReference vr[], std::size_t n,
                             fmi2Real value[]) noexcept {
  if (n > 0 && (!vr || !value)) return fail("fmi2GetReal: null array");
  bool outputsReady = false;
  for (std::size_t k = 0; k < n; ++k) {
    if (vr[k] >= layout_.size())
      return fail("fmi2GetReal: no variable with value reference " + std::to_string(vr[k]));
    const Variable& v = layout_.variables[vr[k]];
    switch (v.role) {
      case Role::Position:
        value[k] = q_(v.index);
        break;
      case Role::Rate:
        value[k] = qd_(v.index);
        break;
      case Role::DerPosition:
        value[k] = qd_(v.index);
        break;
      case Role::DerRate:
        if (!evaluate()) return fmi2Error;
        value[k] = qdd_(v.index);
        break;
      case Role::Input:
        value[k] = u_(v.index);
        break;
      case Role::Output:
        if (!outputsReady) {
          if (!outputs(q_, qd_, y_)) return fail("the outputs are not finite at this state");
          outputsReady = true;
        }
        value[k] = y_(v.index);
        break;
      case Role::Parameter:
        value[k] = parameters_[v.index];
        break;
      case Role::Integrator:
        return fail("fmi2GetReal: " + v.name + " is an Enumeration (fmi2GetInteger)");
    }
  }
  return fmi2OK;
}

std::string Instance::refusal(const Variable& v, double value) {
  const std::string is = v.name + " = " + std::to_string(value);
  switch (v.index) {
    case Rk4Step:
      return value > 0.0 && value <= 1.0 ? "" : is + ": expected a step in (0, 1] s";
    case CvodeRtol:
      return value >= 1e-15 && value <= 0.1 ? "" : is + ": expected a tolerance in [1e-15, 0.1]";
    case CvodeAtol:
      return value > 0.0 && value <= 1.0 ? "" : is + ": expected a tolerance in (0, 1]";
    default:
      return value >= 0.0 && value <= 1.0 ? "" : is + ": expected a step in [0, 1] s (0: no limit)";
  }
}

fmi2Status Instance::setReal(const fmi2ValueReference vr[], std::size_t n,
                             const fmi2Real value[]) noexcept {
  if (n > 0 && (!vr || !value)) return fail("fmi2SetReal: null array");
  const bool starting = phase == Phase::Instantiated || phase == Phase::Initialization;
  for (std::size_t k = 0; k < n; ++k) {
    if (vr[k] >= layout_.size())
      return fail("fmi2SetReal: no variable with value reference " + std::to_string(vr[k]));
    const Variable& v = layout_.variables[vr[k]];
    if (!std::isfinite(value[k]))
      return fail("fmi2SetReal: " + v.name + " = " + std::to_string(value[k]) +
                  ": expected a finite number");
    switch (v.role) {
      case Role::Position:
      case Role::Rate:
        if (!starting)
          return fail("fmi2SetReal: " + v.name +
                      " is a state: its start value is set before initialization ends "
                      "(Model Exchange: fmi2SetContinuousStates)");
        (v.role == Role::Position ? q_ : qd_)(v.index) = value[k];
        break;
      case Role::Input:
        u_(v.index) = value[k];
        break;
      case Role::Parameter: {
        if (!starting) return fail("fmi2SetReal: " + v.name + " is fixed after initialization");
        const std::string why = refusal(v, value[k]);
        if (!why.empty()) return fail("fmi2SetReal: " + why);
        parameters_[v.index] = value[k];
        break;
      }
      default:
        return fail("fmi2SetReal: " + v.name + " is computed, it cannot be set");
    }
  }
  evaluated_ = differentiated_ = false;
  return fmi2OK;
}

fmi2Status Instance::getInteger(const fmi2ValueReference vr[], std::size_t n,
                                fmi2Integer value[]) noexcept {
  if (n > 0 && (!vr || !value)) return fail("fmi2GetInteger: null array");
  for (std::size_t k = 0; k < n; ++k) {
    if (vr[k] >= layout_.size() || layout_.variables[vr[k]].role != Role::Integrator)
      return fail("fmi2GetInteger: no Integer or Enumeration variable with value reference " +
                  std::to_string(vr[k]));
    value[k] = static_cast<fmi2Integer>(integrator_);
  }
  return fmi2OK;
}

fmi2Status Instance::setInteger(const fmi2ValueReference vr[], std::size_t n,
                                const fmi2Integer value[]) noexcept {
  if (n > 0 && (!vr || !value)) return fail("fmi2SetInteger: null array");
  const bool starting = phase == Phase::Instantiated || phase == Phase::Initialization;
  for (std::size_t k = 0; k < n; ++k) {
    if (vr[k] >= layout_.size() || layout_.variables[vr[k]].role != Role::Integrator)
      return fail("fmi2SetInteger: no Integer or Enumeration variable with value reference " +
                  std::to_string(vr[k]));
    if (!starting) return fail("fmi2SetInteger: integrator is fixed after initialization");
    if (value[k] < 1 || value[k] > 3)
      return fail("fmi2SetInteger: integrator = " + std::to_string(value[k]) +
                  ": expected 1 (rk4), 2 (cvode_bdf) or 3 (cvode_adams)");
    integrator_ = static_cast<IntegratorKind>(value[k]);
  }
  return fmi2OK;
}

fmi2Status Instance::setTolerance(double tolerance) noexcept {
  const Variable& v = layout_.variables[layout_.parameter(CvodeRtol)];
  const std::string why = refusal(v, tolerance);
  if (!why.empty()) return fail("fmi2SetupExperiment: tolerance: " + why);
  parameters_[CvodeRtol] = tolerance;
  return fmi2OK;
}

fmi2Status Instance::setTime(double t) noexcept {
  if (!std::isfinite(t)) return fail("fmi2SetTime: the time is not finite");
  t_ = t;
  return fmi2OK;
}

fmi2Status Instance::setStates(const fmi2Real x[], std::size_t n) noexcept {
  if (n != states() || (n > 0 && !x))
    return fail("fmi2SetContinuousStates: expected " + std::to_string(states()) + " states, got " +
                std::to_string(n));
  const Eigen::Map<const Eigen::VectorXd> states(x, static_cast<Eigen::Index>(n));
  if (!states.allFinite()) return fail("fmi2SetContinuousStates: a state is not finite");
  const int N = coordinates();
  q_ = states.head(N);
  qd_ = states.tail(N);
  evaluated_ = differentiated_ = false;
  return fmi2OK;
}

fmi2Status Instance::getStates(fmi2Real x[], std::size_t n) noexcept {
  if (n != states() || (n > 0 && !x))
    return fail("fmi2GetContinuousStates: expected " + std::to_string(states()) + " states, got " +
                std::to_string(n));
  const int N = coordinates();
  Eigen::Map<Eigen::VectorXd>(x, N) = q_;
  Eigen::Map<Eigen::VectorXd>(x + N, N) = qd_;
  return fmi2OK;
}

fmi2Status Instance::getDerivatives(fmi2Real dx[], std::size_t n) noexcept {
  if (n != states() || (n > 0 && !dx))
    return fail("fmi2GetDerivatives: expected " + std::to_string(states()) + " derivatives, got " +
                std::to_string(n));
  if (!evaluate()) return fmi2Error;
  const int N = coordinates();
  Eigen::Map<Eigen::VectorXd>(dx, N) = qd_;
  Eigen::Map<Eigen::VectorXd>(dx + N, N) = qdd_;
  return fmi2OK;
}

fmi2Status Instance::directionalDerivative(const fmi2ValueReference unknown[], std::size_t nu,
                                           const fmi2ValueReference known[], std::size_t nk,
                                           const fmi2Real dKnown[], fmi2Real dUnknown[]) noexcept {
  if ((nu > 0 && (!unknown || !dUnknown)) || (nk > 0 && (!known || !dKnown)))
    return fail("fmi2GetDirectionalDerivative: null array");
  dq_.setZero();
  dqd_.setZero();
  du_.setZero();
  for (std::size_t k = 0; k < nk; ++k) {
    if (known[k] >= layout_.size())
      return fail("fmi2GetDirectionalDerivative: no variable " + std::to_string(known[k]));
    const Variable& v = layout_.variables[known[k]];
    if (v.role == Role::Position) {
      dq_(v.index) += dKnown[k];
    } else if (v.role == Role::Rate) {
      dqd_(v.index) += dKnown[k];
    } else if (v.role == Role::Input) {
      du_(v.index) += dKnown[k];
    } else {
      return fail("fmi2GetDirectionalDerivative: " + v.name +
                  " is not a known (a state or an input)");
    }
  }
  bool needJacobians = false, needOutputs = false;
  for (std::size_t k = 0; k < nu; ++k) {
    if (unknown[k] >= layout_.size())
      return fail("fmi2GetDirectionalDerivative: no variable " + std::to_string(unknown[k]));
    const Role r = layout_.variables[unknown[k]].role;
    if (r == Role::DerRate) needJacobians = true;
    if (r == Role::Output) needOutputs = true;
    if (r != Role::DerRate && r != Role::DerPosition && r != Role::Output)
      return fail("fmi2GetDirectionalDerivative: " + layout_.variables[unknown[k]].name +
                  " is not an unknown (a derivative or an output)");
  }
  if (needJacobians) {
    if (!derivatives()) return fmi2Error;
    const auto& J = elastic_ ? elasticJacobians_.dqddDq : jacobians_.dqddDq;
    const auto& Jd = elastic_ ? elasticJacobians_.dqddDqd : jacobians_.dqddDqd;
    const auto& Ju = elastic_ ? elasticJacobians_.dqddDu : jacobians_.dqddDu;
    dqdd_.noalias() = J * dq_;
    dqdd_.noalias() += Jd * dqd_;
    dqdd_.noalias() += Ju * du_;
  }
  if (needOutputs) {  // central differences of the outputs (smooth in q, qd; u does not enter)
    const double scale =
        std::max({dq_.lpNorm<Eigen::Infinity>(), dqd_.lpNorm<Eigen::Infinity>(), 1e-300});
    const double h = 1e-6 / scale;
    qShifted_ = q_ + h * dq_;
    qdShifted_ = qd_ + h * dqd_;
    const bool finitePlus = outputs(qShifted_, qdShifted_, plus_);
    qShifted_ = q_ - h * dq_;
    qdShifted_ = qd_ - h * dqd_;
    if (!finitePlus || !outputs(qShifted_, qdShifted_, minus_))
      return fail("fmi2GetDirectionalDerivative: the outputs are not finite near this state");
    dy_ = (plus_ - minus_) / (2.0 * h);
  }
  for (std::size_t k = 0; k < nu; ++k) {
    const Variable& v = layout_.variables[unknown[k]];
    dUnknown[k] = v.role == Role::DerPosition ? dqd_(v.index)
                  : v.role == Role::DerRate   ? dqdd_(v.index)
                                              : dy_(v.index);
  }
  return fmi2OK;
}

fmi2Status Instance::doStep(double t, double h) noexcept {
  if (!std::isfinite(t) || std::abs(t - t_) > 1e-9 * std::max(1.0, std::abs(t_)))
    return fail("fmi2DoStep: currentCommunicationPoint " + std::to_string(t) +
                " is not the FMU's time " + std::to_string(t_));
  if (!(h > 0.0) || !std::isfinite(h))
    return fail("fmi2DoStep: communicationStepSize " + std::to_string(h) + " must be positive");
  const fmi2Status status = integrator_ == IntegratorKind::Rk4 ? rk4Step(h) : cvodeStep(h);
  if (status != fmi2OK) return status;
  t_ = t + h;
  evaluated_ = differentiated_ = false;
  return fmi2OK;
}

fmi2Status Instance::rk4Step(double h) noexcept {
  // RK4 at rk4_step when h is a whole number of them (as `flexlink simulate`), else at the
  // largest step below rk4_step that divides h; the inputs held over the step
  const double step = parameters_[Rk4Step];
  const double ratio = h / step;
  const double whole = std::round(ratio);
  const bool multiple = whole >= 1.0 && std::abs(ratio - whole) <= 1e-9 * whole;
  const double steps = multiple ? whole : std::ceil(ratio);
  if (steps > 1e8) return fail("fmi2DoStep: more than 1e8 RK4 steps in one communication step");
  if (!engine_->rk4(t_, multiple ? step : h / steps, static_cast<long>(steps), u_, q_, qd_)) {
    phase = Phase::Error;
    return fail("fmi2DoStep: B(q) is not positive definite in the step from t = " +
                std::to_string(t_) + " s (the state left the arm's model)");
  }
  return fmi2OK;
}

fmi2Status Instance::cvodeStep(double h) noexcept {
  try {
    if (!cvodeStarted_) {
      CvodeOptions o;
      o.method = integrator_ == IntegratorKind::CvodeAdams ? CvodeOptions::Method::Adams
                                                           : CvodeOptions::Method::BDF;
      o.relativeTolerance = parameters_[CvodeRtol];
      o.absoluteTolerance = parameters_[CvodeAtol];
      o.maxStep = parameters_[CvodeMaxStep];
      engine_->startCvode(o, t_, q_, qd_);
      cvodeStarted_ = true;
    }
    engine_->cvodeStep(u_, h, q_, qd_);
    return fmi2OK;
  } catch (const std::exception& e) {  // IntegrationError, bad_alloc
    phase = Phase::Error;
    return fail("fmi2DoStep: " + std::string(e.what()));
  }
}

}  // namespace flexlink::fmu
