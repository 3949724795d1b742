// Reading a YAML arm description (schema in README.md) into validated library types. Every
// error names the file, line, column and key path, and what was expected.
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "flexlink/arm/parameters.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/inputs.hpp"

namespace flexlink::tools {

/// A bad input file or command line: exit code 2.
class InputError : public Error {
 public:
  using Error::Error;
};

/// One named simulation of an arm file.
struct Scenario {
  std::string name;
  std::string description;
  Eigen::VectorXd q0, qd0;
  Damping damping;
  std::optional<TorqueProfile<Eigen::Dynamic>> torque;  // empty: zero input
  enum class Integrator { Rk4, Cvode } integrator = Integrator::Rk4;
  double step = 1e-3;  // RK4 step
  CvodeOptions cvode;
  double duration = 2.0;
  double outputStep = 1e-3;
};

struct ArmFile {
  std::string path;
  std::string name;
  ArmParameters arm;
  std::vector<Scenario> scenarios;
  std::string defaultScenario;

  int coordinates() const {
    int n = static_cast<int>(arm.links.size());
    for (const auto& l : arm.links) n += l.modes;
    return n;
  }
  /// The named scenario, or the default one for an empty name; throws InputError.
  const Scenario& scenario(const std::string& name) const;
};

/// Parses and validates `path`; throws InputError with file:line:column: key: message.
ArmFile readArmFile(const std::string& path);

}  // namespace flexlink::tools
