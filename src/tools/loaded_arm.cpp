// LoadedArm's run-time-size paths and the commands' evaluations (compiled here once), and the
// choice of its fixed-size type: every size with a generated kernel (1x1..1x5, 2x1..2x5, 3x1..3x3),
// compiled in fixed_arms_<links>.cpp; with FLEXLINK_RUNNER_ALL_SIZES=OFF only 1x3 and 2x2
// (fixed_arms_few.cpp).
#include "fixed_arms.hpp"

namespace flexlink::tools::runner {

std::unique_ptr<FixedPath> makeFixedPath(const ArmParameters& p) {
  if (auto path = makeExampleSizePath(p)) return path;
  switch (p.links.size()) {
    case 1:
      return makeFixedPath1(p);
    case 2:
      return makeFixedPath2(p);
    case 3:
      return makeFixedPath3(p);
    default:
      return nullptr;
  }
}

StateTerms stateTerms(const DynamicArm& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  return {inertia(arm, q), bias(arm, q, qd), tipPosition(arm, q), totalEnergy(arm, q, qd)};
}

HeldModes heldModes(const DynamicArm& arm, const Eigen::VectorXd& theta, bool withFree) {
  HeldModes m{holdingEquilibrium(arm, theta), {}, {}};
  m.clamped = armModes(arm, m.equilibrium.q, true);
  if (withFree) m.free = armModes(arm, m.equilibrium.q, false);
  return m;
}

}  // namespace flexlink::tools::runner

namespace flexlink::tools {

LoadedArm::LoadedArm(ArmFile file, bool fixedSize, const std::string& scenario)
    : file_(std::move(file)),
      damping_(file_.scenarios.empty() && scenario.empty() ? Damping{}
                                                           : file_.scenario(scenario).damping),
      fixedSizeAllowed_(fixedSize),
      dynamic_(build(file_, damping_)) {
  if (file_.elasticJoints()) {  // (run on run-time sizes: no fixed-size path)
    ArmParameters p = file_.arm;
    p.damping = damping_;
    try {
      elastic_.emplace(p);
    } catch (const Error& e) {
      throw InputError(file_.located(e.what()));
    }
  } else if (fixedSize) {
    ArmParameters p = file_.arm;
    p.damping = damping_;
    fixed_ = runner::makeFixedPath(p);
  }
}

void LoadedArm::forwardDynamicsRows(const RowsIn& Q, const RowsIn& V, const RowsIn& U,
                                    RowsOut out) const noexcept {
  if (elastic_)
    runner::forwardDynamicsRows(*elastic_, Q, V, U, out);
  else if (fixed_)
    fixed_->forwardDynamicsRows(Q, V, U, out);
  else
    runner::forwardDynamicsRows(dynamic_, Q, V, U, out);
}

void LoadedArm::biasRows(const RowsIn& Q, const RowsIn& V, RowsOut out) const noexcept {
  if (fixed_)
    fixed_->biasRows(Q, V, out);
  else
    runner::biasRows(dynamic_, Q, V, out);
}

void LoadedArm::run(const RunRequest& r, SampleSink& sink) const {
  const Scenario s = runner::resolveScenario(file_, links(), coordinates(), r);
  if (!runner::sameDamping(s.damping, damping_)) {
    withScenarioDamping(s.name)->run(r, sink);
    return;
  }
  // joint_motion runs on the dynamic arm (JointMotion has run-time sizes).
  if (elastic_) {
    runner::runScenario(*elastic_, s, r, sink);
  } else if (fixed_ && r.fixedSize && !s.motion) {
    sink.fixedSize = fixed_->name();
    fixed_->run(s, r, sink);
  } else {
    runner::runScenario(dynamic_, s, r, sink);
  }
}

DynamicArm LoadedArm::build(const ArmFile& file, const Damping& damping) {
  ArmParameters p = file.arm;
  p.damping = damping;
  try {
    DynamicArm arm(p);
    requireWellConditioned(arm);
    return arm;
  } catch (const Error& e) {
    throw InputError(file.located(e.what()));
  }
}

}  // namespace flexlink::tools
