// flexlink eval (commands.hpp).
#include <Eigen/Cholesky>
#include <iomanip>
#include <iostream>

#include "commands.hpp"
#include "flexlink/flexlink.hpp"
#include "formatting.hpp"
#include "loaded_arm.hpp"

namespace flexlink::tools {

int evalCommand(const Arguments& a) {
  const ArmFile file = readArmFile(a.file, a.overrides);
  if (file.elasticJoints())
    throw InputError(
        file.located("links[0].joint: flexlink eval prints B(q) and h of rigid "
                     "joints; an arm with elastic joints is evaluated in C++ or "
                     "Python (docs/models.md: elastic joints)"));
  Damping damping;
  if (!file.scenarios.empty()) damping = file.scenario(option(a, "--scenario")).damping;
  const DynamicArm arm = LoadedArm::build(file, damping);
  const Eigen::VectorXd q = vectorOption(a, "--q", arm.coordinates(), ',', arm.links());
  const Eigen::VectorXd qd = vectorOption(a, "--qd", arm.coordinates(), ',', arm.links());
  const std::string format = option(a, "--format", "json");
  if (format != "json" && format != "table")
    throw InputError("--format: expected json or table, got '" + format + "'");
  const runner::StateTerms terms = runner::stateTerms(arm, q, qd);
  const Eigen::MatrixXd& B = terms.B;
  const Eigen::VectorXd& h = terms.h;
  if (!B.allFinite() || !h.allFinite()) {
    std::cerr << "flexlink: warning: B or h is not finite at this state\n";
  } else if (Eigen::LLT<Eigen::MatrixXd>(B).info() != Eigen::Success) {
    std::cerr << "flexlink: warning: B(q) is not positive definite at this state: the "
                 "deflections are too large for the first-order model\n";
  }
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
