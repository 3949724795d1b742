// flexlink eval (commands.hpp).
#include <Eigen/Cholesky>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "flexlink/flexlink.hpp"
#include "formatting.hpp"
#include "loaded_arm.hpp"

namespace flexlink::tools {

namespace {

// What eval prints at a state; the joint torques and motor friction only with elastic joints.
struct EvalTerms {
  Eigen::VectorXd q, qd;
  Eigen::MatrixXd B;
  Eigen::VectorXd h, K;
  Eigen::MatrixXd D;
  Eigen::VectorXd jointTorque, motorFriction;  // empty for rigid joints
  Eigen::Vector2d tip;
  double energy;
};

int print(const EvalTerms& t, bool positiveDefinite, const std::string& format) {
  const bool elastic = t.jointTorque.size() > 0;
  if (!t.B.allFinite() || !t.h.allFinite() || !t.jointTorque.allFinite() ||
      !t.motorFriction.allFinite()) {
    std::cerr << "flexlink: warning: B or h is not finite at this state\n";
  } else if (!positiveDefinite) {
    std::cerr << "flexlink: warning: B(q) is not positive definite at this state: the "
                 "deflections are too large for the first-order model\n";
  }
  if (format == "json") {
    Json out = {{"q", vectorJson(t.q)},     {"qd", vectorJson(t.qd)}, {"B", matrixJson(t.B)},
                {"h", vectorJson(t.h)},     {"K", vectorJson(t.K)},   {"D", matrixJson(t.D)},
                {"tip", vectorJson(t.tip)}, {"energy", t.energy}};
    if (elastic) {
      out["joint_torque"] = vectorJson(t.jointTorque);
      out["motor_friction"] = vectorJson(t.motorFriction);
    }
    std::cout << std::setprecision(17) << out.dump(2, ' ', false, Json::error_handler_t::replace)
              << "\n";
    return 0;
  }
  const Eigen::IOFormat fmt(8, 0, "  ", "\n", "  ");
  std::cout << (elastic ? "B (the mass matrix of q and theta_m) =\n" : "B =\n") << t.B.format(fmt)
            << "\nh =\n"
            << t.h.transpose().format(fmt)
            << (elastic ? "\nK (diagonal, the links) =\n" : "\nK (diagonal) =\n")
            << t.K.transpose().format(fmt) << (elastic ? "\nD (the links) =\n" : "\nD =\n")
            << t.D.format(fmt);
  if (elastic)
    std::cout << "\njoint torque =\n"
              << t.jointTorque.transpose().format(fmt) << "\nmotor friction =\n"
              << t.motorFriction.transpose().format(fmt);
  std::cout << "\ntip = " << t.tip.transpose() << "\nenergy = " << std::setprecision(12) << t.energy
            << "\n";
  return 0;
}

// An arm with elastic joints at x = (q, theta_m): the mass matrix M(x), h with the motors' zero
// rows (the rotors add no velocity terms), the link model's K and D, the joint torques and the
// motor friction; with them M x'' = (Q tau - h - K q - D q' - g, u - tau / r - f) (docs/cli.md).
int evalElastic(const Arguments& a, const ElasticJointArm<DynamicArm>& arm,
                const std::string& format) {
  const DynamicArm& links = arm.linkArm();
  const int N = links.coordinates(), n = arm.links();
  EvalTerms t;
  t.q = vectorOption(a, "--q", arm.coordinates(), ',', n);
  t.qd = vectorOption(a, "--qd", arm.coordinates(), ',', n);
  t.B = inertia(arm, t.q);
  t.h = Eigen::VectorXd::Zero(arm.coordinates());
  t.h.head(N) = bias(links, t.q.head(N), t.qd.head(N));
  t.K = links.stiffness();
  t.D = links.damping();
  t.jointTorque = jointTorques(arm, t.q, t.qd);
  t.motorFriction = motorFriction(arm, t.qd);
  t.tip = tipPosition(arm, t.q);
  t.energy = totalEnergy(arm, t.q, t.qd);
  return print(t, inertiaPositiveDefinite(arm, t.q), format);
}

}  // namespace

int evalCommand(const Arguments& a) {
  const ArmFile file = readArmFile(a.file, a.overrides);
  const std::string format = option(a, "--format", "json");
  if (format != "json" && format != "table")
    throw InputError("--format: expected json or table, got '" + format + "'");
  if (file.elasticJoints()) {
    const LoadedArm loaded(file, false, option(a, "--scenario"));
    return evalElastic(a, *loaded.elastic(), format);
  }
  Damping damping;
  if (!file.scenarios.empty()) damping = file.scenario(option(a, "--scenario")).damping;
  const DynamicArm arm = LoadedArm::build(file, damping);
  EvalTerms t;
  t.q = vectorOption(a, "--q", arm.coordinates(), ',', arm.links());
  t.qd = vectorOption(a, "--qd", arm.coordinates(), ',', arm.links());
  runner::StateTerms terms = runner::stateTerms(arm, t.q, t.qd);
  t.B = std::move(terms.B);
  t.h = std::move(terms.h);
  t.K = arm.stiffness();
  t.D = arm.damping();
  t.tip = terms.tip;
  t.energy = terms.energy;
  return print(t, Eigen::LLT<Eigen::MatrixXd>(t.B).info() == Eigen::Success, format);
}

}  // namespace flexlink::tools
