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

void warnIfNotFinite(bool finite, bool positiveDefinite) {
  if (!finite) {
    std::cerr << "flexlink: warning: B or h is not finite at this state\n";
  } else if (!positiveDefinite) {
    std::cerr << "flexlink: warning: B(q) is not positive definite at this state: the "
                 "deflections are too large for the first-order model\n";
  }
}

// An arm with elastic joints at x = (q, theta_m): the mass matrix M(x), h with the motors' zero
// rows (the rotors add no velocity terms), the link model's K and D, the joint torques and the
// motor friction; with them M x'' = (Q tau - h - K q - D q' - g, u - tau / r - f) (docs/cli.md).
int evalElastic(const Arguments& a, const ElasticJointArm<DynamicArm>& arm,
                const std::string& format) {
  const DynamicArm& links = arm.linkArm();
  const int N = links.coordinates(), n = arm.links();
  const Eigen::VectorXd x = vectorOption(a, "--q", arm.coordinates(), ',', n);
  const Eigen::VectorXd xd = vectorOption(a, "--qd", arm.coordinates(), ',', n);
  const Eigen::MatrixXd B = inertia(arm, x);
  Eigen::VectorXd h = Eigen::VectorXd::Zero(arm.coordinates());
  h.head(N) = bias(links, x.head(N), xd.head(N));
  const Eigen::VectorXd tau = jointTorques(arm, x, xd);
  const Eigen::VectorXd friction = motorFriction(arm, xd);
  const Eigen::Vector2d tip = tipPosition(arm, x);
  const double energy = totalEnergy(arm, x, xd);
  warnIfNotFinite(B.allFinite() && h.allFinite() && tau.allFinite() && friction.allFinite(),
                  inertiaPositiveDefinite(arm, x));
  if (format == "json") {
    const Json out = {{"q", vectorJson(x)},
                      {"qd", vectorJson(xd)},
                      {"B", matrixJson(B)},
                      {"h", vectorJson(h)},
                      {"K", vectorJson(links.stiffness())},
                      {"D", matrixJson(links.damping())},
                      {"joint_torque", vectorJson(tau)},
                      {"motor_friction", vectorJson(friction)},
                      {"tip", vectorJson(tip)},
                      {"energy", energy}};
    std::cout << std::setprecision(17) << out.dump(2, ' ', false, Json::error_handler_t::replace)
              << "\n";
  } else {
    const Eigen::IOFormat fmt(8, 0, "  ", "\n", "  ");
    std::cout << "B (the mass matrix of q and theta_m) =\n"
              << B.format(fmt) << "\nh =\n"
              << h.transpose().format(fmt) << "\nK (diagonal, the links) =\n"
              << links.stiffness().transpose().format(fmt) << "\nD (the links) =\n"
              << links.damping().format(fmt) << "\njoint torque =\n"
              << tau.transpose().format(fmt) << "\nmotor friction =\n"
              << friction.transpose().format(fmt) << "\ntip = " << tip.transpose()
              << "\nenergy = " << std::setprecision(12) << energy << "\n";
  }
  return 0;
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
  const Eigen::VectorXd q = vectorOption(a, "--q", arm.coordinates(), ',', arm.links());
  const Eigen::VectorXd qd = vectorOption(a, "--qd", arm.coordinates(), ',', arm.links());
  const runner::StateTerms terms = runner::stateTerms(arm, q, qd);
  const Eigen::MatrixXd& B = terms.B;
  const Eigen::VectorXd& h = terms.h;
  warnIfNotFinite(B.allFinite() && h.allFinite(),
                  Eigen::LLT<Eigen::MatrixXd>(B).info() == Eigen::Success);
  const Eigen::Vector2d& tip = terms.tip;
  const double energy = terms.energy;
  if (format == "json") {
    const Json out = {{"q", vectorJson(q)},
                      {"qd", vectorJson(qd)},
                      {"B", matrixJson(B)},
                      {"h", vectorJson(h)},
                      {"K", vectorJson(arm.stiffness())},
                      {"D", matrixJson(arm.damping())},
                      {"tip", vectorJson(tip)},
                      {"energy", energy}};
    std::cout << std::setprecision(17) << out.dump(2, ' ', false, Json::error_handler_t::replace)
              << "\n";
  } else {
    const Eigen::IOFormat fmt(8, 0, "  ", "\n", "  ");
    std::cout << "B =\n"
              << B.format(fmt) << "\nh =\n"
              << h.transpose().format(fmt) << "\nK (diagonal) =\n"
              << arm.stiffness().transpose().format(fmt) << "\nD =\n"
              << arm.damping().format(fmt) << "\ntip = " << tip.transpose()
              << "\nenergy = " << std::setprecision(12) << energy << "\n";
  }
  return 0;
}

}  // namespace flexlink::tools
