#include "arm_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <sstream>

namespace flexlink::tools {
namespace {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& path,
                         const std::string& message) const {
    std::ostringstream out;
    out << file_;
    if (at.IsDefined() && at.Mark().line >= 0)
      out << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
    out << ": " << path << ": " << message;
    throw InputError(out.str());
  }

  void requireMap(const YAML::Node& node, const std::string& path) const {
    if (!node.IsMap()) fail(node, path, "expected a mapping of keys to values");
  }

  /// Rejects keys outside `allowed` (typos), naming the key's line.
  void checkKeys(const YAML::Node& node, const std::string& path,
                 const std::set<std::string>& allowed) const {
    requireMap(node, path);
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first, join(path, key), "unknown key (expected one of: " + list + ")");
      }
    }
  }

  YAML::Node require(const YAML::Node& node, const std::string& path,
                     const std::string& key) const {
    const YAML::Node child = node[key];
    if (!child) fail(node, join(path, key), "missing required key '" + key + "'");
    return child;
  }

  double number(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(node, path, "expected a number");
    double value = 0.0;
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, path, "expected a number, got '" + node.as<std::string>() + "'");
    }
    if (!std::isfinite(value))
      fail(node, path, "expected a finite number, got " + node.as<std::string>());
    return value;
  }
  double positive(const YAML::Node& node, const std::string& path) const {
    const double v = number(node, path);
    if (!(v > 0.0)) fail(node, path, "expected a positive number, got " + node.as<std::string>());
    return v;
  }
  double nonNegative(const YAML::Node& node, const std::string& path) const {
    const double v = number(node, path);
    if (v < 0.0) fail(node, path, "expected a non-negative number, got " + node.as<std::string>());
    return v;
  }
  double optionalNumber(const YAML::Node& map, const std::string& path, const std::string& key,
                        double fallback, bool nonNeg = true, bool pos = false) const {
    const YAML::Node n = map[key];
    if (!n) return fallback;
    return pos      ? positive(n, join(path, key))
           : nonNeg ? nonNegative(n, join(path, key))
                    : number(n, join(path, key));
  }
  int count(const YAML::Node& node, const std::string& path) const {
    const double v = number(node, path);
    if (v < 0.0 || v != std::floor(v) || v > 1000)
      fail(node, path, "expected a whole number >= 0, got " + node.as<std::string>());
    return static_cast<int>(v);
  }
  std::string text(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(node, path, "expected a string");
    return node.as<std::string>();
  }
  std::string choice(const YAML::Node& node, const std::string& path,
                     const std::set<std::string>& options) const {
    const std::string v = text(node, path);
    if (!options.count(v)) {
      std::string list;
      for (const auto& o : options) list += (list.empty() ? "" : ", ") + o;
      fail(node, path, "expected one of " + list + ", got '" + v + "'");
    }
    return v;
  }
  Eigen::VectorXd vector(const YAML::Node& node, const std::string& path, int size) const {
    if (!node.IsSequence())
      fail(node, path, "expected a list of " + std::to_string(size) + " numbers");
    if (static_cast<int>(node.size()) != size) {
      fail(node, path,
           "expected " + std::to_string(size) + " numbers, got " + std::to_string(node.size()));
    }
    Eigen::VectorXd v(size);
    for (int i = 0; i < size; ++i) v(i) = number(node[i], path + "[" + std::to_string(i) + "]");
    return v;
  }

  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }

 private:
  std::string file_;
};

Damping readDamping(const Reader& r, const YAML::Node& node, const std::string& path, int links) {
  r.checkKeys(node, path, {"joint", "structural", "value"});
  Damping d;
  if (node["joint"]) {
    const Eigen::VectorXd j = r.vector(node["joint"], path + ".joint", links);
    for (int i = 0; i < links; ++i) {
      if (j(i) < 0)
        r.fail(node["joint"][i], path + ".joint[" + std::to_string(i) + "]",
               "expected a non-negative number");
      d.joint.push_back(j(i));
    }
  }
  if (node["structural"]) {
    const std::string s = r.choice(node["structural"], path + ".structural",
                                   {"none", "sqrt_stiffness", "modal_ratio"});
    d.structural = s == "none"             ? Damping::Structural::None
                   : s == "sqrt_stiffness" ? Damping::Structural::SqrtStiffness
                                           : Damping::Structural::ModalRatio;
  }
  d.value = r.optionalNumber(node, path, "value",
                             d.structural == Damping::Structural::SqrtStiffness ? 0.1 : 0.0);
  return d;
}

TorqueProfile<Eigen::Dynamic> readTorque(const Reader& r, const YAML::Node& node,
                                         const std::string& path, int links) {
  r.requireMap(node, path);
  const std::string type = r.choice(r.require(node, path, "type"), path + ".type",
                                    {"zero", "constant", "table", "bang_bang", "sinusoid"});
  using P = TorqueProfile<Eigen::Dynamic>;
  if (type == "zero") {
    r.checkKeys(node, path, {"type"});
    return P::constant(Eigen::VectorXd::Zero(links));
  }
  if (type == "constant") {
    r.checkKeys(node, path, {"type", "value"});
    return P::constant(r.vector(r.require(node, path, "value"), path + ".value", links));
  }
  if (type == "table") {
    r.checkKeys(node, path, {"type", "times", "values"});
    const YAML::Node times = r.require(node, path, "times"),
                     values = r.require(node, path, "values");
    if (!times.IsSequence() || times.size() == 0)
      r.fail(times, path + ".times", "expected a non-empty list of times [s]");
    if (!values.IsSequence() || values.size() != times.size()) {
      r.fail(values, path + ".values",
             "expected one torque vector per time (" + std::to_string(times.size()) + ")");
    }
    std::vector<double> t;
    std::vector<Eigen::VectorXd> v;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const std::string tp = path + ".times[" + std::to_string(k) + "]";
      t.push_back(r.number(times[k], tp));
      if (k > 0 && !(t[k] > t[k - 1])) r.fail(times[k], tp, "times must increase strictly");
      v.push_back(r.vector(values[k], path + ".values[" + std::to_string(k) + "]", links));
    }
    return P::table(t, v);
  }
  if (type == "bang_bang") {
    r.checkKeys(node, path, {"type", "amplitude", "switch_time", "stop_time"});
    const Eigen::VectorXd a =
        r.vector(r.require(node, path, "amplitude"), path + ".amplitude", links);
    const double ts = r.nonNegative(r.require(node, path, "switch_time"), path + ".switch_time");
    const YAML::Node stop = r.require(node, path, "stop_time");
    const double te = r.nonNegative(stop, path + ".stop_time");
    if (te < ts) r.fail(stop, path + ".stop_time", "expected stop_time >= switch_time");
    return P::bangBang(a, ts, te);
  }
  r.checkKeys(node, path, {"type", "amplitude", "frequency", "phase", "offset"});
  const Eigen::VectorXd a =
      r.vector(r.require(node, path, "amplitude"), path + ".amplitude", links);
  const double f = r.nonNegative(r.require(node, path, "frequency"), path + ".frequency");
  const double phase = r.optionalNumber(node, path, "phase", 0.0, false);
  const Eigen::VectorXd offset = node["offset"] ? r.vector(node["offset"], path + ".offset", links)
                                                : Eigen::VectorXd::Zero(links);
  return P::sinusoid(a, f, phase, offset);
}

void readIntegrator(const Reader& r, const YAML::Node& node, const std::string& path, Scenario& s) {
  r.checkKeys(node, path,
              {"type", "step", "method", "rtol", "atol", "max_step", "max_steps", "jacobian"});
  const std::string type =
      r.choice(r.require(node, path, "type"), path + ".type", {"rk4", "cvode"});
  s.integrator = type == "rk4" ? Scenario::Integrator::Rk4 : Scenario::Integrator::Cvode;
  s.step = r.optionalNumber(node, path, "step", s.step, true, true);
  if (node["method"]) {
    s.cvode.method = r.choice(node["method"], path + ".method", {"bdf", "adams"}) == "bdf"
                         ? CvodeOptions::Method::BDF
                         : CvodeOptions::Method::Adams;
  }
  if (node["jacobian"]) {
    s.cvode.jacobian = r.choice(node["jacobian"], path + ".jacobian",
                                {"difference_quotient", "structured"}) == "structured"
                           ? CvodeOptions::Jacobian::Structured
                           : CvodeOptions::Jacobian::DifferenceQuotient;
  }
  s.cvode.relativeTolerance =
      r.optionalNumber(node, path, "rtol", s.cvode.relativeTolerance, true, true);
  s.cvode.absoluteTolerance =
      r.optionalNumber(node, path, "atol", s.cvode.absoluteTolerance, true, true);
  s.cvode.maxStep = r.optionalNumber(node, path, "max_step", 0.0);
  if (node["max_steps"]) s.cvode.maxSteps = r.count(node["max_steps"], path + ".max_steps");
}

}  // namespace

const Scenario& ArmFile::scenario(const std::string& wanted) const {
  const std::string name = wanted.empty() ? defaultScenario : wanted;
  for (const auto& s : scenarios) {
    if (s.name == name) return s;
  }
  std::string list;
  for (const auto& s : scenarios) list += (list.empty() ? "" : ", ") + s.name;
  throw InputError(path + ": unknown scenario '" + name +
                   "' (the file defines: " + (list.empty() ? "none" : list) + ")");
}

ArmFile readArmFile(const std::string& path) {
  const Reader r(path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ": cannot open the file");
  } catch (const YAML::ParserException& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  }
  ArmFile file;
  file.path = path;
  r.checkKeys(root, "",
              {"name", "description", "links", "payload", "boundary_conditions", "gravity",
               "scenarios", "default_scenario"});
  if (root["name"]) file.name = r.text(root["name"], "name");
  const YAML::Node links = r.require(root, "", "links");
  if (!links.IsSequence() || links.size() == 0)
    r.fail(links, "links", "expected a non-empty list of links");
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string p = "links[" + std::to_string(i) + "]";
    const YAML::Node l = links[i];
    r.checkKeys(l, p, {"length", "density", "rigidity", "modes", "hub_mass", "hub_inertia"});
    LinkParameters link;
    link.length = r.positive(r.require(l, p, "length"), p + ".length");
    link.density = r.positive(r.require(l, p, "density"), p + ".density");
    link.rigidity = r.positive(r.require(l, p, "rigidity"), p + ".rigidity");
    link.modes = r.count(r.require(l, p, "modes"), p + ".modes");
    link.hubMass = r.optionalNumber(l, p, "hub_mass", 0.0);
    link.hubInertia = r.optionalNumber(l, p, "hub_inertia", 0.0);
    file.arm.links.push_back(link);
  }
  const int n = static_cast<int>(file.arm.links.size());
  if (const YAML::Node payload = root["payload"]) {
    r.checkKeys(payload, "payload", {"mass", "inertia"});
    file.arm.payload.mass = r.optionalNumber(payload, "payload", "mass", 0.0);
    file.arm.payload.inertia = r.optionalNumber(payload, "payload", "inertia", 0.0);
  }
  if (const YAML::Node bc = root["boundary_conditions"]) {
    r.checkKeys(bc, "boundary_conditions", {"first_moment", "reference_angles"});
    if (bc["first_moment"]) {
      file.arm.boundary.firstMoment =
          r.choice(bc["first_moment"], "boundary_conditions.first_moment", {"zero", "exact"}) ==
                  "zero"
              ? BoundaryConditions::FirstMoment::Zero
              : BoundaryConditions::FirstMoment::ExactAtReference;
    }
    if (bc["reference_angles"]) {
      const Eigen::VectorXd ref =
          r.vector(bc["reference_angles"], "boundary_conditions.reference_angles", n);
      file.arm.boundary.referenceAngles.assign(ref.data(), ref.data() + n);
    }
  }
  if (root["gravity"]) {
    const Eigen::VectorXd g = r.vector(root["gravity"], "gravity", 2);
    file.arm.gravity = {g(0), g(1)};
  }
  const int N = file.coordinates();
  if (const YAML::Node scenarios = root["scenarios"]) {
    r.requireMap(scenarios, "scenarios");
    for (const auto& kv : scenarios) {
      Scenario s;
      s.name = kv.first.as<std::string>();
      const std::string p = "scenarios." + s.name;
      const YAML::Node node = kv.second;
      r.checkKeys(
          node, p,
          {"description", "initial", "damping", "torque", "integrator", "duration", "output_step"});
      if (node["description"]) s.description = r.text(node["description"], p + ".description");
      s.q0 = Eigen::VectorXd::Zero(N);
      s.qd0 = Eigen::VectorXd::Zero(N);
      if (const YAML::Node init = node["initial"]) {
        r.checkKeys(init, p + ".initial", {"q", "qd"});
        if (init["q"]) s.q0 = r.vector(init["q"], p + ".initial.q", N);
        if (init["qd"]) s.qd0 = r.vector(init["qd"], p + ".initial.qd", N);
      }
      if (node["damping"]) s.damping = readDamping(r, node["damping"], p + ".damping", n);
      if (node["torque"]) {
        try {
          s.torque = readTorque(r, node["torque"], p + ".torque", n);
        } catch (const InvalidParameter& e) {
          r.fail(node["torque"], p + ".torque", e.what());
        }
      }
      if (node["integrator"]) readIntegrator(r, node["integrator"], p + ".integrator", s);
      s.duration = r.optionalNumber(node, p, "duration", s.duration, true, true);
      s.outputStep = r.optionalNumber(node, p, "output_step", s.outputStep, true, true);
      s.cvode.duration = s.duration;
      s.cvode.outputStep = s.outputStep;
      file.scenarios.push_back(s);
    }
  }
  if (root["default_scenario"]) {
    file.defaultScenario = r.text(root["default_scenario"], "default_scenario");
    bool found = false;
    for (const auto& s : file.scenarios) found = found || s.name == file.defaultScenario;
    if (!found)
      r.fail(root["default_scenario"], "default_scenario",
             "no scenario named '" + file.defaultScenario + "'");
  } else if (!file.scenarios.empty()) {
    file.defaultScenario = file.scenarios.front().name;
  }
  try {
    file.arm.validate();
  } catch (const Error& e) {
    throw InputError(path + ": " + e.what());
  }
  return file;
}

}  // namespace flexlink::tools
