#include "flexlink/io/arm_file.hpp"

#include <sys/stat.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <tuple>

#include "nearest_name.hpp"
#include "yaml_document.hpp"

namespace flexlink::tools {
namespace {

class Reader {
 public:
  explicit Reader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& path,
                         const std::string& message) const {
    throw InputError(locate(at) + ": " + path + ": " + message);
  }

  void requireMap(const YAML::Node& node, const std::string& path) const {
    if (!node.IsMap()) fail(node, path, "expected a mapping of keys to values");
  }

  /// Rejects keys outside `allowed` (typos), naming the key's line.
  /// The keys of a mapping, each a plain scalar and none twice.
  std::vector<std::string> keys(const YAML::Node& node, const std::string& path) const {
    requireMap(node, path);
    std::vector<std::string> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail(kv.first, path, "expected a plain key, got a collection");
      const std::string key = kv.first.Scalar();
      for (const auto& k : seen) {
        if (k == key) fail(kv.first, join(path, key), "duplicate key");
      }
      seen.push_back(key);
    }
    return seen;
  }

  void checkKeys(const YAML::Node& node, const std::string& path,
                 const std::set<std::string>& allowed) const {
    keys(node, path);
    for (const auto& kv : node) {
      const std::string key = kv.first.Scalar();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first, join(path, key),
             "unknown key" + didYouMean(key, allowed) + " (expected one of: " + list + ")");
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
  /// A whole number in [low, high].
  long whole(const YAML::Node& node, const std::string& path, long low, long high,
             const std::string& why = "") const {
    const double v = number(node, path);
    if (v != std::floor(v) || v < static_cast<double>(low) || v > static_cast<double>(high)) {
      fail(node, path,
           "expected a whole number in " + std::to_string(low) + ".." + std::to_string(high) +
               (why.empty() ? "" : " (" + why + ")") + ", got " + node.Scalar());
    }
    return static_cast<long>(v);
  }
  /// A number in [low, high] (low > 0: positive).
  double ranged(const YAML::Node& node, const std::string& path, double low, double high) const {
    const double v = number(node, path);
    if (!(v >= low && v <= high)) {
      fail(node, path,
           "expected a number in [" + formatLimit(low) + ", " + formatLimit(high) +
               "] (docs/cli.md: limits of arm files), got " + node.Scalar());
    }
    return v;
  }
  double optionalRanged(const YAML::Node& map, const std::string& path, const std::string& key,
                        double fallback, double low, double high) const {
    const YAML::Node n = map[key];
    return n ? ranged(n, join(path, key), low, high) : fallback;
  }
  std::string locate(const YAML::Node& at) const {
    std::ostringstream out;
    out << file_;
    if (at.IsDefined() && at.Mark().line >= 0)
      out << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
    else if (at.IsDefined())  // only overrides make nodes without a place in the file
      out << " (override)";
    return out.str();
  }
  std::string text(const YAML::Node& node, const std::string& path) const {
    if (!node.IsScalar()) fail(node, path, "expected a string");
    return node.Scalar();
  }
  std::string choice(const YAML::Node& node, const std::string& path,
                     const std::set<std::string>& options) const {
    const std::string v = text(node, path);
    if (!options.count(v)) {
      std::string list;
      for (const auto& o : options) list += (list.empty() ? "" : ", ") + o;
      fail(node, path, "expected one of " + list + ", got '" + v + "'" + didYouMean(v, options));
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

/// links[i].joint: {stiffness, damping, motor_inertia, gear_ratio, friction: {viscous, coulomb,
/// smoothing}}; stiffness and motor_inertia required.
JointParameters readJoint(const Reader& r, const YAML::Node& node, const std::string& path) {
  using L = FileLimits;
  r.requireMap(node, path);
  r.checkKeys(node, path, {"stiffness", "damping", "motor_inertia", "gear_ratio", "friction"});
  JointParameters j;
  j.stiffness = r.ranged(r.require(node, path, "stiffness"), path + ".stiffness",
                         std::numeric_limits<double>::min(), L::maxJointStiffness);
  j.damping = r.optionalRanged(node, path, "damping", 0.0, 0.0, L::maxJointDamping);
  j.motorInertia = r.ranged(r.require(node, path, "motor_inertia"), path + ".motor_inertia",
                            std::numeric_limits<double>::min(), L::maxInertia);
  j.gearRatio = r.optionalRanged(node, path, "gear_ratio", 1.0, L::minGearRatio, L::maxGearRatio);
  if (const YAML::Node f = node["friction"]) {
    const std::string fp = path + ".friction";
    r.requireMap(f, fp);
    r.checkKeys(f, fp, {"viscous", "coulomb", "smoothing"});
    j.friction.viscous = r.optionalRanged(f, fp, "viscous", 0.0, 0.0, L::maxJointDamping);
    j.friction.coulomb = r.optionalRanged(f, fp, "coulomb", 0.0, 0.0, L::maxFrictionTorque);
    j.friction.smoothing = r.optionalRanged(f, fp, "smoothing", j.friction.smoothing,
                                            L::minSmoothing, L::maxSmoothing);
  }
  return j;
}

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

using TorqueInterpolation = TorqueProfile<Eigen::Dynamic>::Interpolation;

TorqueInterpolation readInterpolation(const Reader& r, const YAML::Node& node,
                                      const std::string& path) {
  if (!node["interpolation"]) return TorqueInterpolation::Hold;
  return r.choice(node["interpolation"], path + ".interpolation", {"hold", "linear"}) == "linear"
             ? TorqueInterpolation::Linear
             : TorqueInterpolation::Hold;
}

/// At most 32 characters of a cell for a message.
std::string shortened(const std::string& text) {
  return text.size() <= 32 ? text : text.substr(0, 32) + "...";
}

/// The tables of one arm file's scenarios: each CSV file is read once (a file named again, by
/// the same or another name, is the same table), the rows of all scenarios' tables are counted
/// against FileLimits::maxTableRows, and the files read are listed (ArmFile::inputs).
struct Tables {
  std::map<std::tuple<dev_t, ino_t, int>, std::pair<TorqueProfile<Eigen::Dynamic>, std::size_t>>
      csv;
  std::size_t rows = 0;
  std::vector<std::string> files;

  void count(const Reader& r, const YAML::Node& at, const std::string& path, std::size_t more) {
    rows += more;
    if (rows > FileLimits::maxTableRows) {
      r.fail(at, path,
             "the tables of the file's scenarios hold more than " +
                 std::to_string(FileLimits::maxTableRows) +
                 " rows in all, each scenario's counted (docs/cli.md: limits of arm files)");
    }
  }
};

/// Torque samples from a CSV file: an optional header row, then rows t,u1..un (t strictly
/// increasing). `armPath` locates a relative file name; errors name the CSV's line and column.
TorqueProfile<Eigen::Dynamic> readTorqueCsv(const Reader& r, const YAML::Node& fileNode,
                                            const std::string& path, const std::string& armPath,
                                            int links, TorqueInterpolation interpolation,
                                            Tables& tables) {
  constexpr std::size_t kMaxBytes = 16u << 20, kMaxRows = 1000000;
  std::string name = r.text(fileNode, path);
  if (name.empty()) r.fail(fileNode, path, "expected the name of a CSV file");
  if (name.front() != '/' && !armPath.empty() && armPath.front() != '<') {
    const std::size_t slash = armPath.rfind('/');
    if (slash != std::string::npos) name = armPath.substr(0, slash + 1) + name;
  }
  struct stat info {};
  if (::stat(name.c_str(), &info) != 0) r.fail(fileNode, path, "cannot open " + name);
  if (!S_ISREG(info.st_mode)) r.fail(fileNode, path, name + " is not a regular file");
  if (static_cast<std::size_t>(info.st_size) > kMaxBytes)
    r.fail(fileNode, path, name + " is larger than 16 MiB");
  const auto key = std::make_tuple(info.st_dev, info.st_ino, static_cast<int>(interpolation));
  if (const auto seen = tables.csv.find(key); seen != tables.csv.end()) {
    tables.count(r, fileNode, path, seen->second.second);
    return seen->second.first;
  }
  tables.files.push_back(name);
  std::ifstream in(name, std::ios::binary);
  if (!in) r.fail(fileNode, path, "cannot open " + name);
  std::vector<double> times;
  std::vector<Eigen::VectorXd> values;
  std::string line;
  int lineNumber = 0;
  const auto bad = [&](std::size_t column, const std::string& why) {
    throw InputError(name + ":" + std::to_string(lineNumber) + ":" + std::to_string(column + 1) +
                     ": " + why + " (" + r.locate(fileNode) + ": " + path + ")");
  };
  while (std::getline(in, line)) {
    ++lineNumber;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    std::vector<std::pair<std::size_t, std::string>> cells;  // (column, text)
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      cells.emplace_back(start, line.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    std::vector<double> row;
    const auto parse = [](const std::string& text, double& v) {
      std::size_t used = 0;
      try {
        v = std::stod(text, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      return used > 0 && text.find_first_not_of(" \t", used) == std::string::npos;
    };
    // Line 1 is a header if none of its cells is a number; a row with some numbers is data
    // (a typo in the first data row was taken for a header and the row dropped without a word).
    bool numeric = true;
    if (lineNumber == 1) {
      double ignored = 0.0;
      numeric = false;
      for (const auto& cell : cells) numeric = numeric || parse(cell.second, ignored);
    }
    for (const auto& [column, text] : cells) {
      if (!numeric) break;
      double v = 0.0;
      if (!parse(text, v)) {
        bad(column, "expected a number, got '" + shortened(text) + "'" +
                        (lineNumber == 1 ? " (a header row holds names only)" : ""));
      }
      if (!std::isfinite(v)) bad(column, "expected a finite number, got '" + shortened(text) + "'");
      row.push_back(v);
    }
    if (!numeric) {
      if (cells.size() != static_cast<std::size_t>(links) + 1)
        bad(0, "the header has " + std::to_string(cells.size()) + " columns, expected t and " +
                   std::to_string(links) + " torques");
      continue;
    }
    if (row.size() != static_cast<std::size_t>(links) + 1)
      bad(0, "expected " + std::to_string(links + 1) + " numbers (t, u1..u" +
                 std::to_string(links) + "), got " + std::to_string(row.size()));
    if (!times.empty() && !(row[0] > times.back()))
      bad(cells[0].first, "times must increase strictly");
    if (times.size() == kMaxRows) bad(0, "more than 1000000 rows");
    times.push_back(row[0]);
    values.push_back(Eigen::Map<const Eigen::VectorXd>(row.data() + 1, links));
  }
  if (times.empty()) r.fail(fileNode, path, name + " holds no torque rows");
  tables.count(r, fileNode, path, times.size());
  const auto table = TorqueProfile<Eigen::Dynamic>::table(times, values, interpolation);
  return tables.csv.emplace(key, std::make_pair(table, times.size())).first->second.first;
}

TorqueProfile<Eigen::Dynamic> readTorque(const Reader& r, const YAML::Node& node,
                                         const std::string& path, int links,
                                         const std::string& armPath, Tables& tables) {
  r.requireMap(node, path);
  const std::string type = r.choice(r.require(node, path, "type"), path + ".type",
                                    {"zero", "constant", "table", "csv", "bang_bang", "sinusoid"});
  using P = TorqueProfile<Eigen::Dynamic>;
  if (type == "csv") {
    r.checkKeys(node, path, {"type", "file", "interpolation"});
    return readTorqueCsv(r, r.require(node, path, "file"), path + ".file", armPath, links,
                         readInterpolation(r, node, path), tables);
  }
  if (type == "zero") {
    r.checkKeys(node, path, {"type"});
    return P::constant(Eigen::VectorXd::Zero(links));
  }
  if (type == "constant") {
    r.checkKeys(node, path, {"type", "value"});
    return P::constant(r.vector(r.require(node, path, "value"), path + ".value", links));
  }
  if (type == "table") {
    r.checkKeys(node, path, {"type", "times", "values", "interpolation"});
    const YAML::Node times = r.require(node, path, "times"),
                     values = r.require(node, path, "values");
    if (!times.IsSequence() || times.size() == 0)
      r.fail(times, path + ".times", "expected a non-empty list of times [s]");
    if (!values.IsSequence() || values.size() != times.size()) {
      r.fail(values, path + ".values",
             "expected one torque vector per time (" + std::to_string(times.size()) + ")");
    }
    tables.count(r, times, path + ".times", times.size());
    std::vector<double> t;
    std::vector<Eigen::VectorXd> v;
    for (std::size_t k = 0; k < times.size(); ++k) {
      const std::string tp = path + ".times[" + std::to_string(k) + "]";
      t.push_back(r.number(times[k], tp));
      if (k > 0 && !(t[k] > t[k - 1])) r.fail(times[k], tp, "times must increase strictly");
      v.push_back(r.vector(values[k], path + ".values[" + std::to_string(k) + "]", links));
    }
    return P::table(t, v, readInterpolation(r, node, path));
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

JointMotion<Eigen::Dynamic> readJointMotion(const Reader& r, const YAML::Node& node,
                                            const std::string& path, int links, Tables& tables) {
  r.requireMap(node, path);
  const std::string type =
      r.choice(r.require(node, path, "type"), path + ".type", {"rest_to_rest", "spin_up", "table"});
  using M = JointMotion<Eigen::Dynamic>;
  if (type == "table") {  // rows (t, theta, theta', theta''), quintic Hermite between them
    r.checkKeys(node, path, {"type", "times", "positions", "rates", "accelerations"});
    const YAML::Node times = r.require(node, path, "times");
    if (!times.IsSequence() || times.size() < 2)
      r.fail(times, path + ".times", "expected a list of at least 2 times [s], from 0");
    const std::size_t rows = times.size();
    tables.count(r, times, path + ".times", rows);
    std::vector<double> t;
    for (std::size_t k = 0; k < rows; ++k) {
      const std::string tp = path + ".times[" + std::to_string(k) + "]";
      t.push_back(r.number(times[k], tp));
      if (k == 0 && t[0] != 0.0) r.fail(times[k], tp, "the first time must be 0");
      if (k > 0 && !(t[k] > t[k - 1])) r.fail(times[k], tp, "times must increase strictly");
    }
    const auto columns = [&](const char* key) {
      const YAML::Node list = r.require(node, path, key);
      const std::string kp = path + "." + key;
      if (!list.IsSequence() || list.size() != rows)
        r.fail(list, kp, "expected one vector per time (" + std::to_string(rows) + ")");
      Eigen::MatrixXd m(links, static_cast<Eigen::Index>(rows));
      for (std::size_t k = 0; k < rows; ++k) {
        m.col(static_cast<Eigen::Index>(k)) =
            r.vector(list[k], kp + "[" + std::to_string(k) + "]", links);
      }
      return m;
    };
    return M::table(t, columns("positions"), columns("rates"), columns("accelerations"));
  }
  const bool rest = type == "rest_to_rest";
  const char* amount = rest ? "amplitude" : "rate";
  r.checkKeys(node, path, {"type", "start", amount, "duration"});
  const Eigen::VectorXd start = node["start"] ? r.vector(node["start"], path + ".start", links)
                                              : Eigen::VectorXd::Zero(links);
  const Eigen::VectorXd a = r.vector(r.require(node, path, amount), path + "." + amount, links);
  const double T = r.positive(r.require(node, path, "duration"), path + ".duration");
  return rest ? M::restToRest(start, a, T) : M::spinUp(start, a, T);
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
  using L = FileLimits;
  s.cvode.relativeTolerance = r.optionalRanged(node, path, "rtol", s.cvode.relativeTolerance,
                                               L::minRelativeTolerance, L::maxRelativeTolerance);
  s.cvode.absoluteTolerance = r.optionalRanged(node, path, "atol", s.cvode.absoluteTolerance,
                                               L::minAbsoluteTolerance, L::maxAbsoluteTolerance);
  s.cvode.maxStep = r.optionalNumber(node, path, "max_step", 0.0);
  if (node["max_steps"])
    s.cvode.maxSteps = r.whole(node["max_steps"], path + ".max_steps", 1, L::maxCvodeSteps,
                               "CVODE steps per output interval");
}

Location firstInvalidUtf8(const std::string& text);  // (below)

/// A copy of `node` without places in the text (so that errors in it name the override).
YAML::Node withoutMarks(const YAML::Node& node) {
  if (node.IsScalar()) return YAML::Node(node.Scalar());
  YAML::Node copy;
  if (node.IsSequence()) {
    copy = YAML::Node(YAML::NodeType::Sequence);
    for (const auto& item : node) copy.push_back(withoutMarks(item));
  } else if (node.IsMap()) {
    copy = YAML::Node(YAML::NodeType::Map);
    for (const auto& kv : node) copy[withoutMarks(kv.first)] = withoutMarks(kv.second);
  }
  return copy;  // null
}

/// One step of an override's key path: a mapping key or a list index.
struct KeyStep {
  std::string name;  // empty: a list index
  std::size_t index = 0;
};

/// A copy of the container `node` whose entry at `step` is `entry` (added at the end if a
/// mapping lacks the key); every other entry is the same node as in `node`.
YAML::Node replacedEntry(const YAML::Node& node, const KeyStep& step, const YAML::Node& entry) {
  if (step.name.empty()) {
    YAML::Node copy(YAML::NodeType::Sequence);
    for (std::size_t k = 0; k < node.size(); ++k) copy.push_back(k == step.index ? entry : node[k]);
    return copy;
  }
  YAML::Node copy(YAML::NodeType::Map);
  bool found = false;
  for (const auto& kv : node) {
    const bool here = kv.first.IsScalar() && kv.first.Scalar() == step.name;
    found = found || here;
    copy.force_insert(kv.first, here ? entry : kv.second);
  }
  if (!found) copy.force_insert(step.name, entry);
  return copy;
}

/// `node` with the value at steps[k..] set to `value`, the containers on the way copied
/// (replacedEntry), so that a node the file shares through an alias changes only here.
YAML::Node withValueAt(const YAML::Node& node, const std::vector<KeyStep>& steps, std::size_t k,
                       const YAML::Node& value) {
  if (k == steps.size()) return value;
  const KeyStep& step = steps[k];
  const YAML::Node child = !step.name.empty() && !node[step.name]
                               ? YAML::Node(YAML::NodeType::Map)
                               : (step.name.empty() ? node[step.index] : node[step.name]);
  return replacedEntry(node, step, withValueAt(child, steps, k + 1, value));
}

/// Sets the value at `o.key` (mapping keys may be new; list indices must exist). `aliases`: the
/// file has aliases, so a node on the key's path may be shared by several places of the file.
void applyOverride(YAML::Node& root, const Override& o, const std::string& path, bool aliases) {
  const std::string where = path + ": override " + o.key;
  if (o.key.size() > 256) throw InputError(path + ": override key longer than 256 characters");
  if (firstInvalidUtf8(o.key).line > 0) throw InputError(path + ": override key: not UTF-8 text");
  if (o.value.size() > FileLimits::maxValueBytes)
    throw InputError(where + ": value longer than " + std::to_string(FileLimits::maxValueBytes) +
                     " characters");
  // (UTF-8, one document, bounded expansion: as a file's text, to as many nodes as characters)
  const YAML::Node value = withoutMarks(loadSingleDocument(
      o.value, path + " (override " + o.key + ")", "a value", nullptr, FileLimits::maxValueBytes));
  // Steps: names separated by '.', each followed by any number of [index].
  std::vector<KeyStep> steps;
  YAML::Node node = root;  // where steps lead (null: a mapping key the file lacks)
  std::string done;
  std::size_t i = 0;
  const auto fail = [&](const std::string& why) { throw InputError(where + ": " + why); };
  while (i < o.key.size()) {
    if (o.key[i] == '[') {
      const std::size_t close = o.key.find(']', i);
      if (close == std::string::npos) fail("unclosed '['");
      const std::string digits = o.key.substr(i + 1, close - i - 1);
      if (digits.empty() || digits.size() > 6 ||
          digits.find_first_not_of("0123456789") != std::string::npos)
        fail("expected a list index in [], got '" + digits + "'");
      const std::size_t index = std::stoul(digits);
      if (!node.IsSequence()) fail((done.empty() ? "the file" : done) + " is not a list");
      if (index >= node.size())
        fail(done + " has " + std::to_string(node.size()) + " entries, no [" + digits + "]");
      done += "[" + digits + "]";
      steps.push_back({"", index});
      i = close + 1;
      const YAML::Node next = node[index];
      node.reset(next);
      if (i < o.key.size() && o.key[i] == '.') ++i;
      continue;
    }
    std::size_t end = o.key.find_first_of(".[", i);
    if (end == std::string::npos) end = o.key.size();
    const std::string name = o.key.substr(i, end - i);
    if (name.empty()) fail("empty key name");
    if (node.IsSequence()) {  // (e.g. links.0.modes: lists take [index])
      const bool index = name.find_first_not_of("0123456789") == std::string::npos;
      const std::string rest = o.key.substr(end);
      fail(done + " is a list: write " + done + "[" + (index ? name : "i") + "]" +
           (index ? rest : "." + name + rest) + " (lists take [index], " + done + " has " +
           std::to_string(node.size()) + " entries)");
    }
    if (!node.IsMap() && !(node.IsNull() && !steps.empty() && !steps.back().name.empty())) {
      if (done.empty()) fail("the file is not a mapping");
      fail(done + " is a value, not a mapping: it has no key '" + name + "' (write " + done +
           "=VALUE to change it)");
    }
    done += (done.empty() ? "" : ".") + name;
    steps.push_back({name, 0});
    i = end;
    const YAML::Node next = node.IsMap() ? node[name] : YAML::Node();
    if (i < o.key.size() && o.key[i] == '[' && !next) fail(done + " does not exist");
    node.reset(next);
    if (i < o.key.size() && o.key[i] == '.') ++i;
  }
  if (steps.empty()) fail("empty key");
  if (!o.key.empty() && o.key.back() == '.') fail("empty key name");
  if (aliases) {  // copy the path: the file may share its nodes through aliases
    root.reset(withValueAt(root, steps, 0, value));
    return;
  }
  YAML::Node at = root;  // no aliases: change the file in place (its nodes keep their lines)
  for (std::size_t k = 0; k + 1 < steps.size(); ++k) {
    const KeyStep& step = steps[k];
    if (!step.name.empty() && !at[step.name]) at[step.name] = YAML::Node(YAML::NodeType::Map);
    const YAML::Node next = step.name.empty() ? at[step.index] : at[step.name];
    at.reset(next);
  }
  if (steps.back().name.empty())
    at[steps.back().index] = value;
  else
    at[steps.back().name] = value;
}

/// A first pass over one YAML document's events, before any node is built: where it starts,
/// how many aliases it has, and how many nodes it holds with every alias expanded, which it
/// refuses beyond FileLimits::maxExpandedNodes at the event that crosses the limit. (It also
/// finds a second document without building it: YAML::LoadAll never returns on some inputs,
/// e.g. a lone ',', which yaml-cpp 0.7 reads as endless empty documents.)
class ExpansionCounter : public YAML::EventHandler {
 public:
  ExpansionCounter(std::string path, std::size_t limit) : path_(std::move(path)), limit_(limit) {}
  YAML::Mark start;
  std::size_t aliases = 0;

  void OnDocumentStart(const YAML::Mark& mark) override { start = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t anchor) override { leaf(mark, anchor); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    ++aliases;
    for (const auto& open : open_) {  // (`&a [*a]`: a node inside itself, an endless graph)
      if (open.first == anchor && anchor != YAML::NullAnchor)
        throw InputError(path_ + ":" + std::to_string(mark.line + 1) + ":" +
                         std::to_string(mark.column + 1) +
                         ": an alias inside the node it names (a cycle)");
    }
    const auto named = sizes_.find(anchor);
    add(mark, named == sizes_.end() ? 1 : named->second);
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                const std::string&) override {
    leaf(mark, anchor);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                       YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t anchor,
                  YAML::EmitterStyle::value) override {
    open(mark, anchor);
  }
  void OnMapEnd() override { close(); }

 private:
  void add(const YAML::Mark& mark, std::size_t nodes) {
    expanded_ += nodes;  // each term <= the limit, so no overflow
    if (expanded_ > limit_) {
      throw InputError(path_ + ":" + std::to_string(mark.line + 1) + ":" +
                       std::to_string(mark.column + 1) + ": the YAML expands to more than " +
                       std::to_string(limit_) +
                       " YAML nodes with its aliases counted as copies (docs/cli.md: limits of "
                       "arm files)");
    }
  }
  void leaf(const YAML::Mark& mark, YAML::anchor_t anchor) {
    add(mark, 1);
    if (anchor != YAML::NullAnchor) sizes_[anchor] = 1;
  }
  void open(const YAML::Mark& mark, YAML::anchor_t anchor) {
    open_.emplace_back(anchor, expanded_);
    add(mark, 1);
  }
  void close() {
    if (open_.empty()) return;
    const auto [anchor, before] = open_.back();
    open_.pop_back();
    if (anchor != YAML::NullAnchor) sizes_[anchor] = expanded_ - before;
  }

  std::string path_;
  std::size_t limit_;
  std::size_t expanded_ = 0;
  std::vector<std::pair<YAML::anchor_t, std::size_t>> open_;  // (anchor, expanded_ at start)
  std::map<YAML::anchor_t, std::size_t> sizes_;               // anchor -> expanded nodes
};

/// The first byte of `text` that is not valid UTF-8, as a location; line 0 if all valid.
Location firstInvalidUtf8(const std::string& text) {
  int line = 1, column = 1;
  const auto* bytes = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t size = text.size();
  for (std::size_t i = 0; i < size;) {
    const unsigned char c = bytes[i];
    const int extra = c < 0x80           ? 0
                      : (c >> 5) == 0x6  ? 1
                      : (c >> 4) == 0xe  ? 2
                      : (c >> 3) == 0x1e ? 3
                                         : -1;
    bool valid = extra >= 0 && i + static_cast<std::size_t>(extra) < size;
    for (int k = 1; valid && k <= extra; ++k) valid = (bytes[i + k] >> 6) == 0x2;
    if (valid && extra > 0) {
      unsigned code = c & (0x3f >> extra);
      for (int k = 1; k <= extra; ++k) code = (code << 6) | (bytes[i + k] & 0x3f);
      const unsigned least[] = {0, 0x80, 0x800, 0x10000};
      valid = code >= least[extra] && code <= 0x10ffff && !(code >= 0xd800 && code <= 0xdfff);
    }
    if (!valid || c == 0) return {line, column};
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += static_cast<std::size_t>(extra) + 1;
  }
  return {0, 0};
}

}  // namespace

const Scenario& ArmFile::scenario(const std::string& wanted) const {
  const std::string name = wanted.empty() ? defaultScenario : wanted;
  for (const auto& s : scenarios) {
    if (s.name == name) return s;
  }
  std::string list;
  std::vector<std::string> names;
  for (const auto& s : scenarios) {
    list += (list.empty() ? "" : ", ") + s.name;
    names.push_back(s.name);
  }
  throw InputError(path + ": unknown scenario '" + name + "'" + didYouMean(name, names) +
                   " (the file defines: " + (list.empty() ? "none" : list) + ")");
}

std::string ArmFile::located(const std::string& message) const {
  Location at = rootLocation;
  if (message.rfind("links[", 0) == 0) {
    const std::size_t close = message.find(']');
    const std::string index = message.substr(6, close == std::string::npos ? 0 : close - 6);
    if (!index.empty() && index.find_first_not_of("0123456789") == std::string::npos &&
        index.size() < 4) {
      const std::size_t i = std::stoul(index);
      if (i < linkLocations.size()) at = linkLocations[i];
    }
  }
  return path + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) + ": " + message;
}

void checkScenarioTimes(const Scenario& s, const std::string& where) {
  using L = FileLimits;
  const std::string at = where + ": ";
  if (!(s.duration > 0.0) || !std::isfinite(s.duration))
    throw InputError(at + "duration must be positive, got " + detail::formatValue(s.duration));
  if (!(s.outputStep > 0.0) || !std::isfinite(s.outputStep))
    throw InputError(at + "output_step must be positive, got " + detail::formatValue(s.outputStep));
  if (s.outputStep > s.duration * (1 + 1e-12)) {
    throw InputError(at + "output_step = " + detail::formatValue(s.outputStep) +
                     " s is longer than the duration " + detail::formatValue(s.duration) + " s");
  }
  const double samples = s.duration / s.outputStep;
  if (samples > L::maxSamples) {
    throw InputError(at + "duration / output_step = " + detail::formatValue(samples) +
                     " samples, more than the limit of " + detail::formatValue(L::maxSamples) +
                     " (raise output_step)");
  }
  if (std::abs(samples - std::round(samples)) > 1e-9 * samples) {
    throw InputError(at + "output_step = " + detail::formatValue(s.outputStep) +
                     " s does not divide the duration " + detail::formatValue(s.duration) + " s");
  }
  if (s.integrator == Scenario::Integrator::Rk4) {
    if (!(s.step > 0.0) || !std::isfinite(s.step))
      throw InputError(at + "the RK4 step must be positive, got " + detail::formatValue(s.step));
    const double steps = s.duration / s.step, every = s.outputStep / s.step;
    if (steps > L::maxSteps) {
      throw InputError(at + "duration / step = " + detail::formatValue(steps) +
                       " RK4 steps, more than the limit of " + detail::formatValue(L::maxSteps));
    }
    if (every < 1.0 - 1e-9) {
      throw InputError(at + "the RK4 step " + detail::formatValue(s.step) +
                       " s is longer than output_step " + detail::formatValue(s.outputStep) +
                       " s (set --output-step, or a smaller --dt)");
    }
    if (std::abs(every - std::round(every)) > 1e-9 * every) {
      throw InputError(at + "output_step = " + detail::formatValue(s.outputStep) +
                       " s is not a whole number of RK4 steps of " + detail::formatValue(s.step) +
                       " s");
    }
  }
}

Override parseOverride(const std::string& text) {
  const std::size_t equals = text.find('=');
  if (equals == std::string::npos || equals == 0)
    throw InputError("override '" + text + "': expected KEY=VALUE, e.g. links[0].modes=3");
  return {text.substr(0, equals), text.substr(equals + 1)};
}

std::string readBoundedFile(const std::string& path, const std::string& what) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) throw InputError(path + ": cannot open the file");
  if (S_ISDIR(info.st_mode)) throw InputError(path + ": is a directory, not " + what);
  if (!S_ISREG(info.st_mode) && !S_ISFIFO(info.st_mode) && !S_ISCHR(info.st_mode))
    throw InputError(path + ": is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (text.size() > FileLimits::maxFileBytes) {
      throw InputError(path + ": larger than " + std::to_string(FileLimits::maxFileBytes) +
                       " bytes; not " + what);
    }
  }
  if (in.bad()) throw InputError(path + ": cannot read the file");
  return text;
}

ArmFile readArmFile(const std::string& path, const std::vector<Override>& overrides) {
  return readArmText(readBoundedFile(path, "a YAML arm file"), path, overrides);
}

YAML::Node loadSingleDocument(const std::string& text, const std::string& path,
                              const std::string& kind, std::size_t* aliases, std::size_t maxNodes) {
  if (const Location bad = firstInvalidUtf8(text); bad.line > 0) {
    throw InputError(path + ":" + std::to_string(bad.line) + ":" + std::to_string(bad.column) +
                     ": not UTF-8 text (YAML requires it)");
  }
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    ExpansionCounter counter(path, maxNodes);
    if (parser.HandleNextDocument(counter)) {
      const YAML::Mark first = counter.start;
      if (aliases) *aliases = counter.aliases;
      if (parser.HandleNextDocument(counter)) {
        const bool stuck = counter.start.pos == first.pos;
        throw InputError(path + ":" + std::to_string(counter.start.line + 1) + ":" +
                         std::to_string(counter.start.column + 1) +
                         (stuck ? ": malformed YAML: unexpected text where a document should start"
                                : ": a second YAML document; " + kind + " holds exactly one"));
      }
    }
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": malformed YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": malformed YAML: " + e.what());
  }
}

ArmFile readArmText(const std::string& text, const std::string& path,
                    const std::vector<Override>& overrides) {
  using L = FileLimits;
  const Reader r(path);
  std::size_t aliases = 0;
  YAML::Node root = loadSingleDocument(text, path, "an arm file", &aliases);
  if (root.IsNull())
    throw InputError(path + ":1:1: the file is empty (expected a mapping with at least 'links:')");
  for (const Override& o : overrides) applyOverride(root, o, path, aliases > 0);
  ArmFile file;
  file.path = path;
  file.text = text;
  file.overrides = overrides;
  file.rootLocation = {root.Mark().line + 1, root.Mark().column + 1};
  r.checkKeys(root, "",
              {"name", "description", "model", "links", "payload", "boundary_conditions", "gravity",
               "rotor_coupling", "scenarios", "default_scenario"});
  if (root["name"]) file.name = r.text(root["name"], "name");
  if (root["model"]) {
    const std::string model =
        r.choice(root["model"], "model", {"first_order", "nonlinear", "geometrically_exact"});
    for (ArmModel m : {ArmModel::FirstOrder, ArmModel::Nonlinear, ArmModel::GeometricallyExact}) {
      if (model == modelName(m)) file.arm.model = m;
    }
  }
  if (root["description"]) file.description = r.text(root["description"], "description");
  const YAML::Node links = r.require(root, "", "links");
  if (!links.IsSequence() || links.size() == 0)
    r.fail(links, "links", "expected a non-empty list of links");
  if (links.size() > static_cast<std::size_t>(L::maxLinks)) {
    r.fail(links, "links",
           "at most " + std::to_string(L::maxLinks) +
               " links (the closed form's table grows "
               "combinatorially with the links; docs/cli.md: limits of arm files), got " +
               std::to_string(links.size()));
  }
  int coordinates = 0;
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string p = "links[" + std::to_string(i) + "]";
    const YAML::Node l = links[i];
    r.checkKeys(l, p,
                {"length", "density", "rigidity", "modes", "hub_mass", "hub_inertia", "joint"});
    file.linkLocations.push_back({l.Mark().line + 1, l.Mark().column + 1});
    LinkParameters link;
    link.length = r.ranged(r.require(l, p, "length"), p + ".length", L::minLength, L::maxLength);
    link.density =
        r.ranged(r.require(l, p, "density"), p + ".density", L::minDensity, L::maxDensity);
    link.rigidity =
        r.ranged(r.require(l, p, "rigidity"), p + ".rigidity", L::minRigidity, L::maxRigidity);
    link.modes = static_cast<int>(
        r.whole(r.require(l, p, "modes"), p + ".modes", 0, L::maxModesPerLink, "modes per link"));
    link.hubMass = r.optionalRanged(l, p, "hub_mass", 0.0, 0.0, L::maxMass);
    link.hubInertia = r.optionalRanged(l, p, "hub_inertia", 0.0, 0.0, L::maxInertia);
    if (const YAML::Node j = l["joint"]) link.joint = readJoint(r, j, p + ".joint");
    if (i > 0 && link.joint.has_value() != file.arm.links.front().joint.has_value()) {
      r.fail(link.joint ? l["joint"] : l, p + (link.joint ? ".joint" : ""),
             std::string(link.joint ? "links[0] has a rigid joint and this one an elastic one"
                                    : "links[0].joint makes the joints elastic and this link "
                                      "has none") +
                 ": the joints are all rigid or all elastic (docs/cli.md: elastic joints)");
    }
    coordinates += 1 + link.modes + (link.joint ? 1 : 0);
    if (coordinates > L::maxCoordinates) {
      r.fail(l["modes"], p + ".modes",
             "the arm has more than " + std::to_string(L::maxCoordinates) +
                 " coordinates n + sum m_i (+ n motor angles with elastic joints; docs/cli.md: "
                 "limits of arm files)");
    }
    file.arm.links.push_back(link);
  }
  const int n = static_cast<int>(file.arm.links.size());
  if (const YAML::Node payload = root["payload"]) {
    r.checkKeys(payload, "payload", {"mass", "inertia"});
    file.arm.payload.mass = r.optionalRanged(payload, "payload", "mass", 0.0, 0.0, L::maxMass);
    file.arm.payload.inertia =
        r.optionalRanged(payload, "payload", "inertia", 0.0, 0.0, L::maxInertia);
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
  if (root["rotor_coupling"]) {
    if (!file.elasticJoints())
      r.fail(root["rotor_coupling"], "rotor_coupling",
             "the rotors' coupling applies to elastic joints (links[i].joint); this arm has none");
    file.arm.rotorCoupling =
        r.choice(root["rotor_coupling"], "rotor_coupling", {"complete", "reduced"}) == "reduced"
            ? RotorCoupling::Reduced
            : RotorCoupling::Complete;
  }
  if (root["gravity"]) {
    const Eigen::VectorXd g = r.vector(root["gravity"], "gravity", 2);
    for (int k = 0; k < 2; ++k) {
      if (std::abs(g(k)) > L::maxGravity)
        r.fail(root["gravity"][k], "gravity[" + std::to_string(k) + "]",
               "expected |g| <= " + detail::formatValue(L::maxGravity) + " m/s^2");
    }
    file.arm.gravity = {g(0), g(1)};
  }
  const int N = file.coordinates();
  Tables tables;
  if (path.empty() || path.front() != '<') file.inputs.push_back(path);
  if (const YAML::Node scenarios = root["scenarios"]) {
    r.keys(scenarios, "scenarios");
    for (const auto& kv : scenarios) {
      Scenario s;
      s.name = kv.first.Scalar();
      const std::string p = "scenarios." + s.name;
      if (s.name.empty()) r.fail(kv.first, "scenarios", "a scenario needs a non-empty name");
      const YAML::Node node = kv.second;
      r.checkKeys(node, p,
                  {"description", "initial", "damping", "torque", "controller", "joint_motion",
                   "integrator", "duration", "output_step"});
      file.scenarioLocations[s.name] = {kv.first.Mark().line + 1, kv.first.Mark().column + 1};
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
          s.torque = readTorque(r, node["torque"], p + ".torque", n, path, tables);
        } catch (const InvalidParameter& e) {
          r.fail(node["torque"], p + ".torque", e.what());
        }
      }
      if (node["integrator"]) readIntegrator(r, node["integrator"], p + ".integrator", s);
      if (const YAML::Node motion = node["joint_motion"]) {
        if (node["torque"])
          r.fail(motion, p + ".joint_motion",
                 "a scenario has a torque or a joint_motion, not both");
        if (file.elasticJoints())
          r.fail(motion, p + ".joint_motion",
                 "prescribed joint motion needs rigid joints; with elastic joints (links[i].joint) "
                 "give motor torques or a pd controller");
        s.motion = readJointMotion(r, motion, p + ".joint_motion", n, tables);
        const auto start = (*s.motion)(0.0);
        const YAML::Node init = node["initial"];
        if (!init || !init["q"]) s.q0.head(n) = start.position;
        if (!init || !init["qd"]) s.qd0.head(n) = start.velocity;
        for (int i = 0; i < n; ++i) {
          if (s.q0(i) != start.position(i) || s.qd0(i) != start.velocity(i)) {
            r.fail(init, p + ".initial",
                   "with joint_motion the joints start at the motion's position and rate at "
                   "t = 0 (q[" +
                       std::to_string(i) + "] = " + detail::formatValue(start.position(i)) +
                       ", qd[" + std::to_string(i) +
                       "] = " + detail::formatValue(start.velocity(i)) +
                       "); give the deflections, or leave q and qd out");
          }
        }
      }
      if (const YAML::Node c = node["controller"]) {
        const std::string cp = p + ".controller";
        if (node["torque"] || node["joint_motion"])
          r.fail(c, cp, "a scenario has one of torque, controller and joint_motion");
        r.requireMap(c, cp);
        r.checkKeys(c, cp, {"type", "target", "kp", "kd"});
        ControllerBlock block;
        block.kind =
            r.choice(r.require(c, cp, "type"), cp + ".type", {"pd", "computed_torque"}) == "pd"
                ? ControllerBlock::Kind::Pd
                : ControllerBlock::Kind::ComputedTorque;
        if (block.kind == ControllerBlock::Kind::ComputedTorque && file.elasticJoints())
          r.fail(c["type"], cp + ".type",
                 "computed_torque needs rigid joints; with elastic joints (links[i].joint) use pd, "
                 "which acts on the motors (docs/cli.md: elastic joints)");
        block.target = r.vector(r.require(c, cp, "target"), cp + ".target", n);
        block.kp = r.vector(r.require(c, cp, "kp"), cp + ".kp", n);
        block.kd = r.vector(r.require(c, cp, "kd"), cp + ".kd", n);
        for (int i = 0; i < n; ++i) {
          if (block.kp(i) < 0.0) r.fail(c["kp"][i], cp + ".kp", "expected gains >= 0");
          if (block.kd(i) < 0.0) r.fail(c["kd"][i], cp + ".kd", "expected gains >= 0");
        }
        s.controller = block;
      }
      s.duration = r.optionalNumber(node, p, "duration", s.duration, true, true);
      s.outputStep = r.optionalNumber(node, p, "output_step", s.outputStep, true, true);
      checkScenarioTimes(s, r.locate(node["duration"] ? node["duration"] : kv.first) + ": " + p);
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
  file.inputs.insert(file.inputs.end(), tables.files.begin(), tables.files.end());
  try {
    file.arm.validate();
  } catch (const Error& e) {
    throw InputError(file.located(e.what()));
  }
  return file;
}

}  // namespace flexlink::tools
