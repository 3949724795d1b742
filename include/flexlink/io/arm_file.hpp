/// \file
/// Reading a YAML arm file (schema in docs/cli.md) into validated library types, as the CLI does.
/// Every error names the file, line, column and key path, and what was expected. Compiled code:
/// link the `flexlink::arm_file` component (yaml-cpp, and CVODE for the scenarios' options).
#pragma once

#include <Eigen/Core>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "flexlink/arm/parameters.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/inputs.hpp"
#include "flexlink/simulate/joint_motion.hpp"
#include "flexlink/simulate/rk4.hpp"

namespace flexlink::tools {

/// A bad input file or command line: exit code 2.
class InputError : public Error {
 public:
  using Error::Error;
};

/// Bounds on what an arm file may ask for (docs/cli.md "Limits of arm files"): each keeps one run
/// within seconds of setup and a bounded amount of memory and disk.
struct FileLimits {
  static constexpr std::size_t maxFileBytes = 1 << 20;  ///< 1 MiB of YAML
  /// Nodes of one YAML text (a file, a --set value, a sweep file) with every alias counted as a
  /// copy of what it names: a few hundred bytes of nested aliases otherwise expand to gigabytes.
  static constexpr std::size_t maxExpandedNodes = 1000000;
  /// Characters of one override's value (`--set`, a sweep key), and its YAML nodes with its
  /// aliases expanded (an override never needs more nodes than characters).
  static constexpr std::size_t maxValueBytes = 65536;
  /// Rows of torque tables (CSV and inline) over all scenarios of a file, a CSV named by several
  /// scenarios counted for each (each holds its own table): bounds the setup's time and memory.
  static constexpr std::size_t maxTableRows = 2000000;
  static constexpr int maxLinks = 6;               ///< table of 6x5: 73378 terms
  static constexpr int maxModesPerLink = 20;       ///< orthogonality verified to 20 modes
  static constexpr int maxCoordinates = 36;        ///< N = n + sum m_i
  static constexpr double maxSamples = 1e7;        ///< rows of one run's output
  static constexpr double maxSteps = 1e8;          ///< RK4 steps of one run
  static constexpr long maxCvodeSteps = 10000000;  ///< CVODE steps per output interval
  static constexpr double minLength = 1e-4, maxLength = 1e3;       ///< [m]
  static constexpr double minDensity = 1e-6, maxDensity = 1e6;     ///< [kg/m]
  static constexpr double minRigidity = 1e-6, maxRigidity = 1e12;  ///< [N m^2]
  static constexpr double maxMass = 1e6;                           ///< [kg], hubs and payload
  static constexpr double maxInertia = 1e6;                        ///< [kg m^2]
  static constexpr double maxGravity = 1e3;                        ///< [m/s^2]
  /// Elastic joints: stiffness [N m/rad], damping [N m s/rad] and friction torques [N m], gear
  /// ratios, and the Coulomb smoothing rate [rad/s].
  static constexpr double maxJointStiffness = 1e9, maxJointDamping = 1e9, maxFrictionTorque = 1e6;
  static constexpr double minGearRatio = 1e-3, maxGearRatio = 1e4;
  static constexpr double minSmoothing = 1e-9, maxSmoothing = 1e6;
  static constexpr double minRelativeTolerance = 1e-15, maxRelativeTolerance = 1.0;
  /// Below 1e-30 CVODE's weighted norms overflow.
  static constexpr double minAbsoluteTolerance = 1e-30, maxAbsoluteTolerance = 1e6;
};

/// A limit of FileLimits as text for messages (15 digits: 1e-30, not 1.0000000000000001e-30).
inline std::string formatLimit(double value) {
  std::ostringstream out;
  out.precision(15);
  out << value;
  return out.str();
}

/// A place in the file (1-based); line 0: no place.
struct Location {
  int line = 0, column = 0;
};

/// A scenario's feedback law (`controller:`) regulating the joints to `target` [rad]:
/// PD: u = kp (target - theta) - kd theta';
/// computed torque: the torques (jointSpaceInverseDynamics) that give the joint accelerations
/// theta'' = kp (target - theta) - kd theta' with the deflections free (gains in 1/s^2, 1/s).
/// A continuous-time law: RK4 evaluates it at every stage.
struct ControllerBlock {
  enum class Kind { Pd, ComputedTorque } kind = Kind::Pd;
  Eigen::VectorXd target, kp, kd;
};

/// One named simulation of an arm file.
struct Scenario {
  std::string name;
  std::string description;
  Eigen::VectorXd q0, qd0;
  Damping damping;
  std::optional<TorqueProfile<Eigen::Dynamic>> torque;  // empty: zero input
  std::optional<ControllerBlock> controller;            // a feedback law instead of torque
  /// Prescribed joint motion (`joint_motion:`): the deflections follow, the torques are output.
  std::optional<JointMotion<Eigen::Dynamic>> motion;
  enum class Integrator { Rk4, Cvode } integrator = Integrator::Rk4;
  double step = 1e-3;  // RK4 step
  CvodeOptions cvode;  // method, Jacobian, tolerances, limits (its times: see cvodeOptions())
  double duration = 2.0;
  double outputStep = 1e-3;

  /// The options of a CVODE run of this scenario: `cvode` with this duration and output step.
  CvodeOptions cvodeOptions() const {
    CvodeOptions o = cvode;
    o.duration = duration;
    o.outputStep = outputStep;
    return o;
  }
  /// The options of an RK4 run of this scenario.
  Rk4Options rk4Options() const {
    Rk4Options o;
    o.step = step;
    o.duration = duration;
    o.outputStep = outputStep;
    return o;
  }
};

/// One change to an arm file before it is read (the CLI's --set, Python, sweeps): `key` a path
/// of mapping keys and list indices (links[0].payload.mass, scenarios.fig9.duration), `value`
/// YAML text (0.2, [0, 0.1], {type: rk4}). The changed file is validated as a whole; errors in
/// a changed value are located "FILE (override KEY)".
struct Override {
  std::string key, value;
};
/// "KEY=VALUE" as an Override; throws InputError naming `text` if there is no '=' or no key.
Override parseOverride(const std::string& text);

struct ArmFile {
  std::string path;
  std::string name, description;
  ArmParameters arm;
  std::vector<Scenario> scenarios;
  std::string defaultScenario;

  /// The link model's coordinates N = n + sum m_i (theta, delta).
  int linkCoordinates() const {
    int n = static_cast<int>(arm.links.size());
    for (const auto& l : arm.links) n += l.modes;
    return n;
  }
  /// True if the joints are elastic (every links[i].joint given): the state is then
  /// x = (theta, delta, theta_m), an ElasticJointArm's.
  bool elasticJoints() const { return !arm.links.empty() && arm.links.front().joint.has_value(); }
  /// The coordinates of a run's state: N, and n more (theta_m) with elastic joints.
  int coordinates() const {
    return linkCoordinates() + (elasticJoints() ? static_cast<int>(arm.links.size()) : 0);
  }
  /// The named scenario, or the default one for an empty name; throws InputError.
  const Scenario& scenario(const std::string& name) const;

  /// Where links[i] starts, and the file's first key (for errors found while building the arm).
  std::vector<Location> linkLocations;
  Location rootLocation{1, 1};
  std::map<std::string, Location> scenarioLocations;
  /// The files this one read: the arm file (unless it came as text) and every torque CSV, which
  /// an output must never replace.
  std::vector<std::string> inputs;
  /// The YAML text and the overrides it was read with (a sweep of this arm starts from them).
  std::string text;
  std::vector<Override> overrides;
  /// "FILE:LINE:COL: message", at the link the message names ("links[i]...") or the file's start.
  std::string located(const std::string& message) const;
};

/// The text of a file the user named (`what` names its kind in messages, e.g. "a sweep file"):
/// a regular file, FIFO or character device of at most FileLimits::maxFileBytes; InputError
/// otherwise.
std::string readBoundedFile(const std::string& path, const std::string& what);

/// Parses and validates `path` after `overrides`; throws InputError with
/// file:line:column: key: message.
ArmFile readArmFile(const std::string& path, const std::vector<Override>& overrides = {});
/// The same for YAML text already in memory (`path` names it in messages).
ArmFile readArmText(const std::string& text, const std::string& path,
                    const std::vector<Override>& overrides = {});

/// Checks a scenario's times after command-line overrides: output_step <= duration and a
/// whole number of output steps in the duration (both integrators), bounded sample and step
/// counts; `where` prefixes the message (e.g. "FILE:LINE:COL: scenarios.fig9").
void checkScenarioTimes(const Scenario& s, const std::string& where);

}  // namespace flexlink::tools
