// flexlink: command-line simulator of planar flexible arms described in YAML.
//   flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]
//                 [--arm-at RAD,.. | --arm-sweep J:FROM:TO:COUNT]
//   flexlink simulate ARM.yaml [--scenario NAME] [-o OUT.csv] [--plot FILE]
//            [--integrator rk4|cvode] [--dt S] [--duration S] [--output-step S]
//            [--rtol R --atol A]
//   flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]
//   flexlink sweep ARM.yaml SWEEP.yaml [-o RESULTS.csv] [--jobs K] [--shard I/N]
// Exit codes: 0 success, 2 bad usage or bad input file, 1 failure during a run.
#include <sys/statvfs.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "flexlink/flexlink.hpp"
#include "flexlink/io/arm_file.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "loaded_arm.hpp"
#include "output.hpp"
#include "sweep.hpp"

using namespace flexlink;
using namespace flexlink::tools;
using Json = nlohmann::ordered_json;

namespace {

constexpr const char* kUsage =
    R"(flexlink - closed-form dynamics of planar flexible arms (De Luca & Siciliano 1991)

Usage:
  flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]
                 [--arm-at RAD,.. | --arm-sweep J:FROM:TO:COUNT]
  flexlink simulate ARM.yaml [--scenario NAME] [-o OUT.csv] [--plot FILE]
                    [--integrator rk4|cvode] [--dt S] [--duration S] [--output-step S]
                    [--rtol R --atol A]
  flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]
  flexlink sweep ARM.yaml SWEEP.yaml [-o RESULTS.csv] [--jobs K] [--shard I/N]
  flexlink --help | --version | COMMAND --help

Exit codes: 0 success, 2 bad usage or bad input file, 1 failure during a run,
130 / 143 interrupted by SIGINT / SIGTERM (a simulation keeps the samples so far).
)";

constexpr const char* kModesHelp =
    R"(flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]
               [--arm-at RAD,.. | --arm-sweep J:FROM:TO:COUNT]

Clamped-mass modes of every link (paper Sec. IV): beta, omega, frequency, phi(l), phi'(l),
v, w, stiffness, and the boundary values M_L, J_L, MD each link's modes were computed with.
  --format F    table (default), json or csv, on stdout
  --plot FILE   draw the mode shapes phi_ij(x) against x/l_i (.png or .svg)
  --samples N   points per link in the plot (default 201)
Arm-level modes instead (the whole linearised arm at a configuration, Sec. VI): natural
frequencies of (K + dg/dq, B(q0)) with the joints clamped and with the joints free, at the
static equilibrium holding the joint angles (zero deflections without gravity).
  --arm-at RAD,..              joint angles theta_1..theta_n [rad] (e.g. 0,1.5708 or 0,90deg)
  --arm-sweep J:FROM:TO:COUNT  sweep theta_J from FROM to TO [rad] in COUNT steps (others 0)
Angles are in radians, as in arm files; a number ending in "deg" is in degrees.
)";

constexpr const char* kSimulateHelp = R"(flexlink simulate ARM.yaml [options]

Runs a scenario of the arm file and writes the CSV
  t,theta1..thetan,delta1_1..deltan_mn,dtheta1..,ddelta1_1..,tip_x,tip_y,energy
(SI units, full double precision); prints a summary on stderr.
  --scenario NAME        scenario of the file (default: the file's default_scenario)
  -o, --output FILE      CSV file (default and "-": stdout); an existing file is replaced
                         atomically keeping its mode, a FIFO or device written in place,
                         the input file refused
  --plot FILE            draw deflections, joint angles and tip path (.png or .svg)
  --integrator rk4|cvode override the scenario's integrator
  --dt S                 RK4 step [s]
  --duration S           simulated time [s]
  --output-step S        sample spacing [s] (a multiple of the RK4 step)
  --rtol R, --atol A     CVODE tolerances
SIGINT / SIGTERM stop the run: the samples so far are written, exit 130 / 143.
)";

constexpr const char* kEvalHelp =
    R"(flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]

Evaluates the model at one state (V: N comma-separated numbers, N = n + sum m_i) and prints
B, h, K (its diagonal), D, the tip position and the energy. D is the scenario's damping.
)";

constexpr const char* kSweepHelp =
    R"(flexlink sweep ARM.yaml SWEEP.yaml [-o RESULTS.csv] [--jobs K] [--shard I/N]

Runs every case of a sweep (README "Sweeps": a grid or list of key-path overrides of the arm
file and the outputs wanted) and writes one CSV row per case:
  index,<keys>,status,<outputs>,message
status: ok, failed (the run stopped: its outputs up to then, the reason in message) or
invalid (the case's arm or scenario was refused, the reason in message).
  -o, --output FILE  CSV file (default and "-": stdout), replaced atomically
  --jobs K           cases run in parallel (default: the number of cores)
  --shard I/N        only the I-th (0-based) of N contiguous slices of the cases; shard 0
                     writes the header, so the shards' files concatenated in order are the
                     whole table (for a job array of a cluster scheduler)
SIGINT / SIGTERM stop the sweep: the rows finished in order are written, exit 130 / 143.
)";

struct Arguments {
  std::string command, file, second;
  std::vector<Override> overrides;  // --set KEY=VALUE, in order
  std::map<std::string, std::string> options;
  bool help = false;
};

Arguments parse(int argc, char** argv) {
  Arguments a;
  const std::map<std::string, std::set<std::string>> allowed = {
      {"modes", {"--format", "--plot", "--samples", "--arm-at", "--arm-sweep", "--set"}},
      {"simulate",
       {"--scenario", "--output", "--plot", "--integrator", "--dt", "--duration", "--output-step",
        "--rtol", "--atol", "--q0", "--qd0", "--format", "--set"}},
      {"eval", {"--q", "--qd", "--format", "--scenario", "--set"}},
      {"sweep", {"--output", "--jobs", "--shard", "--set"}}};
  if (argc < 2) throw InputError(std::string("missing command\n\n") + kUsage);
  a.command = argv[1];
  if (a.command == "--help" || a.command == "-h" || a.command == "--version") return a;
  if (!allowed.count(a.command))
    throw InputError("unknown command '" + a.command + "'\n\n" + kUsage);
  for (int i = 2; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      a.help = true;
      continue;
    }
    if (arg == "-o") arg = "--output";
    if (arg.rfind("--", 0) == 0) {
      std::optional<std::string> value;  // --opt=value or --opt value
      if (const std::size_t equals = arg.find('='); equals != std::string::npos) {
        value = arg.substr(equals + 1);
        arg = arg.substr(0, equals);
      }
      if (!allowed.at(a.command).count(arg))
        throw InputError("flexlink " + a.command + ": unknown option " + arg);
      if (!value) {
        if (i + 1 >= argc)
          throw InputError("flexlink " + a.command + ": option " + arg + " needs a value");
        value = argv[++i];
      }
      if (arg == "--set") {  // repeatable
        a.overrides.push_back(parseOverride(*value));
        continue;
      }
      if (a.options.count(arg))
        throw InputError("flexlink " + a.command + ": option " + arg + " given twice");
      a.options[arg] = *value;
    } else if (a.file.empty()) {
      a.file = arg;
    } else if (a.command == "sweep" && a.second.empty()) {
      a.second = arg;
    } else {
      throw InputError("flexlink " + a.command + ": unexpected argument '" + arg + "'");
    }
  }
  if (!a.help && a.file.empty()) throw InputError("flexlink " + a.command + ": missing ARM.yaml");
  if (!a.help && a.command == "sweep" && a.second.empty())
    throw InputError("flexlink sweep: missing SWEEP.yaml");
  return a;
}

double numberOption(const Arguments& a, const std::string& name, double fallback) {
  const auto it = a.options.find(name);
  if (it == a.options.end()) return fallback;
  try {
    std::size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used != it->second.size() || !std::isfinite(v) || v <= 0.0) throw std::invalid_argument("");
    return v;
  } catch (const std::out_of_range&) {
    throw InputError("option " + name + ": '" + it->second +
                     "' is outside the normal range of double precision");
  } catch (const std::exception&) {
    throw InputError("option " + name + ": expected a positive number, got '" + it->second + "'");
  }
}

/// numberOption within [low, high], the same limits as the arm file's key.
double rangedOption(const Arguments& a, const std::string& name, double fallback, double low,
                    double high) {
  const double v = numberOption(a, name, fallback);
  if (!(v >= low && v <= high)) {
    throw InputError("option " + name + ": expected a number in [" + formatLimit(low) + ", " +
                     formatLimit(high) + "] (README: limits of arm files), got '" +
                     a.options.at(name) + "'");
  }
  return v;
}

std::string option(const Arguments& a, const std::string& name, const std::string& fallback = "") {
  const auto it = a.options.find(name);
  return it == a.options.end() ? fallback : it->second;
}

/// `separator`-separated finite numbers; with `angles`, an item ending in "deg" is in degrees
/// (returned in radians).
Eigen::VectorXd vectorOption(const Arguments& a, const std::string& name, int size,
                             char separator = ',', bool angles = false) {
  const auto it = a.options.find(name);
  if (it == a.options.end()) throw InputError("flexlink " + a.command + ": missing " + name);
  std::vector<double> values;
  std::stringstream in(it->second);
  std::string item;
  while (std::getline(in, item, separator)) {
    try {
      std::size_t used = 0;
      const bool degrees =
          angles && item.size() > 3 && item.compare(item.size() - 3, 3, "deg") == 0;
      const std::string number = degrees ? item.substr(0, item.size() - 3) : item;
      values.push_back(std::stod(number, &used) * (degrees ? M_PI / 180.0 : 1.0));
      if (used != number.size() || !std::isfinite(values.back())) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw InputError("option " + name + ": '" + item + "' is not a finite number");
    }
  }
  if (static_cast<int>(values.size()) != size) {
    throw InputError("option " + name + ": expected " + std::to_string(size) + " " +
                     (separator == ',' ? "comma" : "colon") + "-separated numbers, got " +
                     std::to_string(values.size()));
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), size);
}

/// Shortest text that reads back as the same double.
void appendNumber(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

/// Refuses a run whose output would not fit: estimated size against the free space.
void checkOutputSize(const std::string& path, double rows, int columns) {
  const double bytes = rows * columns * 24.0;
  if (bytes > 4.0 * (1ull << 30)) {
    throw InputError("the output would be about " + std::to_string(static_cast<long>(bytes / 1e6)) +
                     " MB (more than 4 GiB): raise output_step or shorten the duration");
  }
  if (path.empty() || path == "-") return;
  struct statvfs disk {};
  const std::string directory = std::filesystem::path(path).parent_path().string();
  if (::statvfs(directory.empty() ? "." : directory.c_str(), &disk) == 0 &&
      bytes > static_cast<double>(disk.f_bavail) * static_cast<double>(disk.f_frsize)) {
    throw InputError("-o " + path + ": the output would be about " +
                     std::to_string(static_cast<long>(bytes / 1e6)) +
                     " MB, more than the free space there");
  }
}

/// Streams the samples of a run to `out` as CSV rows or as the rows of a JSON document (and every
/// `plotEvery`-th, with the last, as CSV to `plot`), keeping only the energy statistics in
/// memory; stops the run on SIGINT/SIGTERM; a progress line on stderr every 5 s of a long run.
class SampleWriter : public SampleSink {
 public:
  SampleWriter(std::ostream& out, bool json, std::ostream* plot, long plotEvery, double endTime)
      : out_(out), json_(json), plot_(plot), plotEvery_(std::max(1L, plotEvery)), end_(endTime) {}
  void sample(const Sample& s) override {
    throwIfInterrupted();
    row_.clear();
    appendNumber(row_, s.t);
    for (Eigen::Index i = 0; i < s.q.size(); ++i) appendNumber(row_ += ',', s.q(i));
    for (Eigen::Index i = 0; i < s.qd.size(); ++i) appendNumber(row_ += ',', s.qd(i));
    appendNumber(row_ += ',', s.tip(0));
    appendNumber(row_ += ',', s.tip(1));
    appendNumber(row_ += ',', s.energy);
    for (Eigen::Index i = 0; i < s.u.size(); ++i) appendNumber(row_ += ',', s.u(i));
    for (Eigen::Index i = 0; i < s.tipDeflection.size(); ++i)
      appendNumber(row_ += ',', s.tipDeflection(i));
    if (json_) {
      out_ << (count_ ? ",\n  [" : "\n  [") << row_ << ']';
    } else {
      out_ << row_ << '\n';
    }
    if (!out_) throw Error("writing the output failed (disk full?)");
    plotPending_ = plot_ && count_ % plotEvery_ != 0;
    if (plot_ && !plotPending_) *plot_ << row_ << '\n';
    if (count_ == 0) firstEnergy_ = s.energy;
    drift_ = std::max(drift_, std::abs(s.energy - firstEnergy_));
    lastTime_ = s.t;
    ++count_;
    if (count_ % 1024 == 0) progress();
  }
  /// Writes the last sample to the plot data if the decimation skipped it.
  void finish() {
    if (plotPending_) *plot_ << row_ << '\n';
    plotPending_ = false;
  }
  std::size_t size() const noexcept { return count_; }
  double lastTime() const noexcept { return lastTime_; }
  double relativeEnergyDrift() const noexcept {
    return firstEnergy_ == 0.0 ? drift_ : drift_ / std::abs(firstEnergy_);
  }

 private:
  void progress() {
    const auto now = std::chrono::steady_clock::now();
    if (now - lastProgress_ < std::chrono::seconds(5)) return;
    lastProgress_ = now;
    std::fprintf(stderr, "flexlink: t = %.6g of %.6g s (%.0f%%), %zu samples, %.1f s wall\n",
                 lastTime_, end_, end_ > 0 ? 100.0 * lastTime_ / end_ : 100.0, count_,
                 std::chrono::duration<double>(now - start_).count());
  }

  std::ostream& out_;
  bool json_;
  std::ostream* plot_;
  long plotEvery_;
  double end_;
  std::size_t count_ = 0;
  std::string row_;
  bool plotPending_ = false;
  double firstEnergy_ = 0.0, drift_ = 0.0, lastTime_ = 0.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point lastProgress_ = start_;
};

const char* modelName(const DynamicArm& arm) {
  return arm.isNonlinear() ? "nonlinear" : "first_order";
}

std::string columnName(const DynamicArm& arm, int k, bool rate) {
  return (rate ? "d" : "") + coordinateName(arm, k);
}

Json matrixJson(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}
Json vectorJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

/// Arm-level modes at the configurations of --arm-at or --arm-sweep (radians, or "deg").
int armModesReport(const Arguments& a, const ArmFile& file, const DynamicArm& arm,
                   const std::string& format) {
  const int n = arm.links();
  std::vector<Eigen::VectorXd> configurations;
  if (a.options.count("--arm-at") && a.options.count("--arm-sweep"))
    throw InputError("flexlink modes: give --arm-at or --arm-sweep, not both");
  if (a.options.count("--arm-at")) {
    configurations.push_back(vectorOption(a, "--arm-at", n, ',', true));
  } else {
    const Eigen::VectorXd sweep = vectorOption(a, "--arm-sweep", 4, ':', true);
    const int joint = static_cast<int>(sweep(0)), count = static_cast<int>(sweep(3));
    if (sweep(0) != joint || joint < 1 || joint > n)
      throw InputError("--arm-sweep: joint must be a whole number in 1.." + std::to_string(n));
    if (sweep(3) != count || count < 1 || count > 10000)
      throw InputError("--arm-sweep: COUNT must be a whole number in 1..10000");
    for (int k = 0; k < count; ++k) {
      Eigen::VectorXd theta = Eigen::VectorXd::Zero(n);
      theta(joint - 1) = count == 1 ? sweep(1) : sweep(1) + (sweep(2) - sweep(1)) * k / (count - 1);
      configurations.push_back(theta);
    }
  }
  Json rows = Json::array();
  std::vector<std::string> lines;
  for (const Eigen::VectorXd& theta : configurations) {
    const auto eq = holdingEquilibrium(arm, theta);
    const ArmModes clamped = armModes(arm, eq.q, true), free = armModes(arm, eq.q, false);
    rows.push_back({{"theta", vectorJson(theta)},
                    {"theta_deg", vectorJson(theta * (180.0 / M_PI))},
                    {"holding_torque", vectorJson(eq.u)},
                    {"clamped_hz", vectorJson(clamped.frequencyHz)},
                    {"free_hz", vectorJson(free.frequencyHz)}});
  }
  if (format == "json") {
    std::cout << Json{{"arm", file.name}, {"configurations", rows}}.dump(2) << "\n";
    return 0;
  }
  const int clampedCount = arm.coordinates() - n, freeCount = arm.coordinates();
  if (format == "csv") {
    std::cout << std::setprecision(12);
    for (int i = 0; i < n; ++i) std::cout << (i ? "," : "") << "theta" << i + 1;
    for (int k = 0; k < clampedCount; ++k) std::cout << ",clamped" << k + 1 << "_hz";
    for (int k = 0; k < freeCount; ++k) std::cout << ",free" << k + 1 << "_hz";
    std::cout << "\n";
    for (const Json& row : rows) {
      bool first = true;
      for (const auto& key : {"theta", "clamped_hz", "free_hz"}) {
        for (double v : row[key]) {
          std::cout << (first ? "" : ",") << v;
          first = false;
        }
      }
      std::cout << "\n";
    }
    return 0;
  }
  std::printf("%s: arm-level natural frequencies [Hz]%s\n",
              file.name.empty() ? file.path.c_str() : file.name.c_str(),
              arm.hasGravity() ? " at the gravity-loaded equilibrium" : "");
  std::printf("  (negative: unstable, -sqrt(-w^2)/2pi; joints free: torques held)\n\n");
  std::string header;
  for (int i = 0; i < n; ++i) header += "  theta" + std::to_string(i + 1) + "[rad]";
  std::printf("%s  | joints clamped%*s| joints free\n", header.c_str(),
              std::max(0, 10 * clampedCount - 14), "");
  for (const Json& row : rows) {
    for (double v : row["theta"]) std::printf("  %11.4f", v);
    std::printf("  |");
    for (double v : row["clamped_hz"]) std::printf(" %9.4f", v);
    std::printf(" |");
    for (double v : row["free_hz"]) std::printf(" %9.4f", v);
    std::printf("\n");
  }
  return 0;
}

int modes(const Arguments& a) {
  const ArmFile file = readArmFile(a.file, a.overrides);
  const DynamicArm arm = LoadedArm::build(file, {});
  const std::string format = option(a, "--format", "table");
  if (format != "table" && format != "json" && format != "csv")
    throw InputError("--format: expected table, json or csv, got '" + format + "'");
  const double samplesValue = numberOption(a, "--samples", 201);
  if (samplesValue != std::floor(samplesValue) || samplesValue < 2 || samplesValue > 100000)
    throw InputError("--samples: expected a whole number in 2..100000");
  std::unique_ptr<OutputFile> plotFile;
  if (a.options.count("--plot") && !a.options.count("--arm-at") &&
      !a.options.count("--arm-sweep")) {
    requirePlotExtension(a.options.at("--plot"));
    plotFile = std::make_unique<OutputFile>(a.options.at("--plot"), std::vector{a.file}, "--plot");
  }
  if (a.options.count("--arm-at") || a.options.count("--arm-sweep")) {
    if (a.options.count("--plot"))
      throw InputError("flexlink modes: --plot draws link mode shapes, not arm-level modes");
    return armModesReport(a, file, arm, format);
  }
  if (format == "json") {
    Json links = Json::array();
    for (int i = 0; i < arm.links(); ++i) {
      const TipBody& tip = arm.boundary(i);
      Json link = {
          {"index", i + 1},
          {"boundary",
           {{"mass", tip.mass}, {"inertia", tip.inertia}, {"first_moment", tip.firstMoment}}},
          {"modes", Json::array()},
          {"z", Json::array()}};
      if (const auto& set = arm.modeSet(i)) {
        for (int j = 0; j < set->count(); ++j) {
          link["modes"].push_back({{"beta", set->beta()(j)},
                                   {"omega", set->omega()(j)},
                                   {"frequency_hz", set->omega()(j) / (2 * M_PI)},
                                   {"phi_tip", set->tipValue()(j)},
                                   {"dphi_tip", set->tipSlope()(j)},
                                   {"v", set->v()(j)},
                                   {"w", set->w()(j)},
                                   {"stiffness", set->stiffness()(j, j)}});
        }
        link["z"] = matrixJson(set->z());
      }
      links.push_back(link);
    }
    std::cout << Json{{"model", modelName(arm)}, {"links", links}}.dump(2) << "\n";
  } else if (format == "csv") {
    std::cout << "link,mode,beta,omega,frequency_hz,phi_tip,dphi_tip,v,w,stiffness,boundary_mass,"
                 "boundary_inertia,boundary_first_moment\n";
    std::cout << std::setprecision(17);
    for (int i = 0; i < arm.links(); ++i) {
      if (const auto& set = arm.modeSet(i)) {
        for (int j = 0; j < set->count(); ++j) {
          std::cout << i + 1 << "," << j + 1 << "," << set->beta()(j) << "," << set->omega()(j)
                    << "," << set->omega()(j) / (2 * M_PI) << "," << set->tipValue()(j) << ","
                    << set->tipSlope()(j) << "," << set->v()(j) << "," << set->w()(j) << ","
                    << set->stiffness()(j, j) << "," << arm.boundary(i).mass << ","
                    << arm.boundary(i).inertia << "," << arm.boundary(i).firstMoment << "\n";
        }
      }
    }
  } else {
    std::printf("%s\n", file.name.empty() ? file.path.c_str() : file.name.c_str());
    if (!file.description.empty()) std::printf("%s\n", file.description.c_str());
    std::printf("model: %s\n", modelName(arm));
    for (int i = 0; i < arm.links(); ++i) {
      const TipBody& tip = arm.boundary(i);
      std::printf("\nlink %d: M_L = %.6g kg, J_L = %.6g kg m^2, MD = %.6g kg m\n", i + 1, tip.mass,
                  tip.inertia, tip.firstMoment);
      const auto& set = arm.modeSet(i);
      if (!set) {
        std::printf("  rigid (no modes)\n");
        continue;
      }
      std::printf("  %4s %12s %12s %10s %10s %10s %10s %10s %12s\n", "mode", "beta [1/m]",
                  "omega[rad/s]", "f [Hz]", "phi(l)", "phi'(l)", "v [kg]", "w [kg m]", "k [N/m]");
      for (int j = 0; j < set->count(); ++j) {
        std::printf("  %4d %12.6f %12.6f %10.5f %10.4f %10.4f %10.6f %10.6f %12.6g\n", j + 1,
                    set->beta()(j), set->omega()(j), set->omega()(j) / (2 * M_PI),
                    set->tipValue()(j), set->tipSlope()(j), set->v()(j), set->w()(j),
                    set->stiffness()(j, j));
      }
    }
  }
  if (plotFile) {
    const int samples = static_cast<int>(samplesValue);
    const PrivateDirectory directory;
    const TemporaryPath csv(directory.file("modes.csv"));
    {
      std::ofstream o(csv.path());
      o << "xi";
      for (int i = 0; i < arm.links(); ++i) {
        for (int j = 0; j < arm.modes(i); ++j) o << ",phi" << i + 1 << j + 1;
      }
      o << "\n" << std::setprecision(10);
      for (int s = 0; s < samples; ++s) {
        const double xi = static_cast<double>(s) / (samples - 1);
        o << xi;
        for (int i = 0; i < arm.links(); ++i) {
          for (int j = 0; j < arm.modes(i); ++j)
            o << "," << arm.modeSet(i)->shape(j).value(xi * arm.link(i).length);
        }
        o << "\n";
      }
      if (!o.flush()) throw Error("cannot write the plot data");
    }
    std::vector<Panel> panels;
    int column = 2;
    for (int i = 0; i < arm.links(); ++i) {
      if (arm.modes(i) == 0) continue;
      Panel p{"Mode shapes of link " + std::to_string(i + 1) +
                  " (M_L = " + detail::formatValue(arm.boundary(i).mass).substr(0, 6) + " kg)",
              "x / l_" + std::to_string(i + 1) + " [-]",
              "phi_" + std::to_string(i + 1) + "j(x) [-]",
              1,
              {},
              {}};
      for (int j = 0; j < arm.modes(i); ++j) {
        p.yColumns.push_back(column++);
        p.labels.push_back("phi_" + std::to_string(i + 1) + std::to_string(j + 1));
      }
      panels.push_back(p);
    }
    if (panels.empty()) throw InputError("--plot: the arm has no flexible link to draw");
    plotPanels(csv.path(), panels, "Clamped-mass mode shapes", *plotFile,
               std::min(2, static_cast<int>(panels.size())));
    std::cerr << "flexlink: mode shapes drawn to " << plotFile->path() << "\n";
  }
  return 0;
}

int simulate(const Arguments& a) {
  const ArmFile file = readArmFile(a.file, a.overrides);
  const int n = static_cast<int>(file.arm.links.size()), N = file.coordinates();
  RunRequest request;
  request.scenario = option(a, "--scenario");
  if (a.options.count("--integrator")) {
    request.integrator = a.options.at("--integrator");
    if (request.integrator != "rk4" && request.integrator != "cvode")
      throw InputError("--integrator: expected rk4 or cvode, got '" + request.integrator + "'");
  }
  if (a.options.count("--dt")) request.dt = numberOption(a, "--dt", 0.0);
  if (a.options.count("--duration")) request.duration = numberOption(a, "--duration", 0.0);
  if (a.options.count("--output-step")) request.outputStep = numberOption(a, "--output-step", 0.0);
  if (a.options.count("--rtol"))
    request.rtol = rangedOption(a, "--rtol", 0.0, FileLimits::minRelativeTolerance,
                                FileLimits::maxRelativeTolerance);
  if (a.options.count("--atol"))
    request.atol = rangedOption(a, "--atol", 0.0, FileLimits::minAbsoluteTolerance,
                                FileLimits::maxAbsoluteTolerance);
  if (a.options.count("--q0")) request.q0 = vectorOption(a, "--q0", N);
  if (a.options.count("--qd0")) request.qd0 = vectorOption(a, "--qd0", N);
  const std::string format = option(a, "--format", "csv");
  if (format != "csv" && format != "json")
    throw InputError("--format: expected csv or json, got '" + format + "'");
  Scenario s;
  try {  // the scenario after the options, checked as a run will check it
    s = runner::resolveScenario(file, n, N, request);
  } catch (const InvalidParameter& e) {
    throw InputError(std::string("flexlink simulate: ") + e.what());
  }
  const std::string output = option(a, "--output"), plotPath = option(a, "--plot");
  if (!plotPath.empty()) {
    requirePlotExtension(plotPath);
    std::error_code e1, e2;
    if (!output.empty() && output != "-" &&
        std::filesystem::weakly_canonical(output, e1) ==
            std::filesystem::weakly_canonical(plotPath, e2))
      throw InputError("--plot and -o name the same file " + plotPath);
  }
  const LoadedArm loaded(file, true, s.name == "free" && file.scenarios.empty() ? "" : s.name);
  const DynamicArm& arm = loaded.dynamic();
  const double rows = std::round(s.duration / s.outputStep) + 1;
  checkOutputSize(output, rows, 2 * N + 4 + 2 * n);
  // Opened before the run: a place that cannot be written is an input error, not a lost run.
  OutputFile csv(output.empty() ? "-" : output, {file.path}, "-o");
  std::unique_ptr<OutputFile> plotFile;
  std::unique_ptr<PrivateDirectory> plotDirectory;
  std::unique_ptr<TemporaryPath> plotData;
  std::ofstream plotStream;
  if (!plotPath.empty()) {
    std::vector<std::string> inputs = {file.path};
    if (!output.empty() && output != "-") inputs.push_back(output);
    plotFile = std::make_unique<OutputFile>(plotPath, inputs, "--plot");
    plotDirectory = std::make_unique<PrivateDirectory>();
    plotData = std::make_unique<TemporaryPath>(plotDirectory->file("data.csv"));
    plotStream.open(plotData->path());
  }
  std::vector<std::string> columns = {"t"};
  for (int k = 0; k < N; ++k) columns.push_back(columnName(arm, k, false));
  for (int k = 0; k < N; ++k) columns.push_back(columnName(arm, k, true));
  columns.insert(columns.end(), {"tip_x", "tip_y", "energy"});
  for (int i = 0; i < n; ++i) columns.push_back("u" + std::to_string(i + 1));
  for (int i = 0; i < n; ++i) columns.push_back("tip_deflection" + std::to_string(i + 1));
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  header += "\n";
  if (format == "json") {
    const Json meta = {
        {"arm", file.name}, {"scenario", s.name}, {"model", modelName(arm)}, {"columns", columns}};
    const std::string text = meta.dump();
    csv.stream() << text.substr(0, text.size() - 1) << ",\"data\": [";
  } else {
    csv.stream() << header;
  }
  if (plotFile) plotStream << header;
  constexpr double kPlotRows = 10000;  // gnuplot needs no more to draw a run
  SampleWriter recorder(csv.stream(), format == "json", plotFile ? &plotStream : nullptr,
                        static_cast<long>(std::ceil(rows / kPlotRows)),
                        s.cvode.startTime + s.duration);
  int status = 0;
  std::string failure;
  const auto start = std::chrono::steady_clock::now();
  try {
    loaded.run(request, recorder);
    if (!recorder.failure.empty()) {
      failure = recorder.failure;
      status = 1;
    }
  } catch (const Interrupted& e) {
    failure = e.what();
    status = 128 + interruptSignal();
  } catch (const InvalidParameter& e) {
    throw InputError(std::string("scenario ") + s.name + ": " + e.what());
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  recorder.finish();
  if (format == "json") csv.stream() << "\n]}\n";
  csv.commit();  // also after a failure or an interrupt: the samples so far
  const bool conservative =
      arm.damping().cwiseAbs().maxCoeff() == 0.0 && !s.motion && !s.controller &&
      (!s.torque || (s.torque->kind() == TorqueProfile<Eigen::Dynamic>::Kind::Constant &&
                     (*s.torque)(0.0).cwiseAbs().maxCoeff() == 0.0));
  std::fprintf(
      stderr,
      "flexlink: scenario %s, integrator %s%s%s, %ld steps, %ld RHS evaluations, wall %.3f ms, "
      "%s %.3e, %zu samples%s%s\n",
      s.name.c_str(), recorder.integrator.c_str(), recorder.fixedSize.empty() ? "" : " on ",
      recorder.fixedSize.c_str(), recorder.stats.steps, recorder.stats.rhsEvaluations,
      (recorder.wallSeconds > 0 ? recorder.wallSeconds : wall) * 1e3,
      conservative ? "relative energy drift" : "relative energy change (damped or forced)",
      recorder.relativeEnergyDrift(), recorder.size(), csv.toStdout() ? "" : " written to ",
      csv.toStdout() ? "" : output.c_str());
  if (status == 1) {
    std::fprintf(stderr, "flexlink: the run failed: %s (samples up to then were written)\n",
                 failure.c_str());
  } else if (status != 0) {
    std::fprintf(stderr,
                 "flexlink: %s at t = %.6g s: partial run, the %zu samples so far were written\n",
                 failure.c_str(), recorder.lastTime(), recorder.size());
    return status;
  }
  if (plotFile && recorder.size() > 1) {
    plotStream.close();
    std::vector<Panel> panels;
    for (int i = 0; i < n; ++i) {
      if (arm.modes(i) == 0) continue;
      Panel p{"Deflections of link " + std::to_string(i + 1), "t [s]", "delta [m]", 1, {}, {}};
      for (int j = 0; j < arm.modes(i); ++j) {
        p.yColumns.push_back(2 + arm.offset(i) + j);
        p.labels.push_back("delta_" + std::to_string(i + 1) + "_" + std::to_string(j + 1));
      }
      panels.push_back(p);
    }
    Panel joints{"Joint angles", "t [s]", "theta [rad]", 1, {}, {}};
    for (int i = 0; i < n; ++i) {
      joints.yColumns.push_back(2 + i);
      joints.labels.push_back("theta_" + std::to_string(i + 1));
    }
    panels.push_back(joints);
    panels.push_back(
        Panel{"Tip path", "tip x [m]", "tip y [m]", 2 + 2 * N, {3 + 2 * N}, {"tip"}, false});
    plotPanels(plotData->path(), panels,
               (file.name.empty() ? std::string("flexlink") : file.name) + ": scenario " + s.name,
               *plotFile, 2);
    std::fprintf(stderr, "flexlink: plot drawn to %s\n", plotPath.c_str());
  }
  return status;
}

int evaluate(const Arguments& a) {
  const ArmFile file = readArmFile(a.file, a.overrides);
  Damping damping;
  if (!file.scenarios.empty()) damping = file.scenario(option(a, "--scenario")).damping;
  const DynamicArm arm = LoadedArm::build(file, damping);
  const Eigen::VectorXd q = vectorOption(a, "--q", arm.coordinates());
  const Eigen::VectorXd qd = vectorOption(a, "--qd", arm.coordinates());
  const std::string format = option(a, "--format", "json");
  if (format != "json" && format != "table")
    throw InputError("--format: expected json or table, got '" + format + "'");
  const Eigen::MatrixXd B = inertia(arm, q);
  const Eigen::VectorXd h = bias(arm, q, qd);
  if (!B.allFinite() || !h.allFinite()) {
    std::cerr << "flexlink: warning: B or h is not finite at this state\n";
  } else if (Eigen::LLT<Eigen::MatrixXd>(B).info() != Eigen::Success) {
    std::cerr << "flexlink: warning: B(q) is not positive definite at this state: the "
                 "deflections are too large for the first-order model\n";
  }
  const Eigen::Vector2d tip = tipPosition(arm, q);
  const double energy = totalEnergy(arm, q, qd);
  if (format == "json") {
    const Json out = {{"q", vectorJson(q)},
                      {"qd", vectorJson(qd)},
                      {"B", matrixJson(B)},
                      {"h", vectorJson(h)},
                      {"K", vectorJson(arm.stiffness())},
                      {"D", matrixJson(arm.damping())},
                      {"tip", vectorJson(tip)},
                      {"energy", energy}};
    std::cout << std::setprecision(17) << out.dump(2) << "\n";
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

int sweep(const Arguments& a) {
  const std::string armText = readBoundedFile(a.file, "a YAML arm file");
  const ArmFile base = readArmText(armText, a.file, a.overrides);  // valid before any case
  SweepSpec spec = readSweepFile(a.second);
  spec.base = a.overrides;
  if (!spec.scenario.empty()) base.scenario(spec.scenario);  // a scenario the file has
  const int links = static_cast<int>(base.arm.links.size());
  std::size_t shard = 0, shards = 1;
  if (a.options.count("--shard")) {
    const std::string text = a.options.at("--shard");
    const std::size_t slash = text.find('/');
    bool ok = slash != std::string::npos && slash > 0 && slash + 1 < text.size() &&
              text.find_first_not_of("0123456789/") == std::string::npos &&
              slash == text.rfind('/') && slash <= 6 && text.size() - slash <= 7;
    if (ok) {
      shard = std::stoul(text.substr(0, slash));
      shards = std::stoul(text.substr(slash + 1));
      ok = shards >= 1 && shard < shards;
    }
    if (!ok) throw InputError("--shard: expected I/N with 0 <= I < N, got '" + text + "'");
  }
  const double jobsValue =
      rangedOption(a, "--jobs", std::max(1u, std::thread::hardware_concurrency()), 1, 256);
  if (jobsValue != std::floor(jobsValue))
    throw InputError("--jobs: expected a whole number, got '" + a.options.at("--jobs") + "'");
  const long jobs = static_cast<long>(jobsValue);
  const std::string output = option(a, "--output");
  OutputFile csv(output.empty() ? "-" : output, {a.file, a.second}, "-o");
  const auto [first, last] = shardRange(spec.cases(), shard, shards);
  std::vector<std::optional<SweepRow>> rows(last - first);
  std::atomic<std::size_t> next{first};
  const auto start = std::chrono::steady_clock::now();
  const auto work = [&] {
    for (std::size_t i = next++; i < last && !interrupted(); i = next++)
      rows[i - first] = runSweepCase(armText, a.file, spec, i, links);
  };
  std::vector<std::thread> threads;
  for (long k = 1; k < std::min<long>(jobs, static_cast<long>(last - first)); ++k)
    threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (shard == 0) csv.stream() << sweepCsvHeader(spec, links);
  std::size_t written = 0, ok = 0, failed = 0, invalid = 0;
  for (const auto& row : rows) {
    if (!row) break;  // interrupted: the rows finished in order
    csv.stream() << sweepCsvRow(*row);
    ++written;
    ok += row->status == "ok";
    failed += row->status == "failed";
    invalid += row->status == "invalid";
  }
  csv.commit();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr,
               "flexlink: sweep %s: cases %zu..%zu of %zu (shard %zu/%zu), %zu rows (%zu ok, %zu "
               "failed, %zu invalid), %ld jobs, wall %.3f s%s%s\n",
               a.second.c_str(), first, last == first ? first : last - 1, spec.cases(), shard,
               shards, written, ok, failed, invalid, jobs, wall,
               csv.toStdout() ? "" : ", written to ", csv.toStdout() ? "" : output.c_str());
  if (interrupted()) return 128 + interruptSignal();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  installInterruptHandlers();
  try {
    const Arguments a = parse(argc, argv);
    if (a.command == "--help" || a.command == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (a.command == "--version") {
      std::cout << "flexlink " << kVersion << "\n";
      return 0;
    }
    if (a.help) {
      std::cout << (a.command == "modes"      ? kModesHelp
                    : a.command == "simulate" ? kSimulateHelp
                    : a.command == "sweep"    ? kSweepHelp
                                              : kEvalHelp);
      return 0;
    }
    if (a.command == "modes") return modes(a);
    if (a.command == "simulate") return simulate(a);
    if (a.command == "sweep") return sweep(a);
    return evaluate(a);
  } catch (const InputError& e) {
    std::cerr << "flexlink: error: " << e.what() << "\n";
    return 2;
  } catch (const Interrupted& e) {
    std::cerr << "flexlink: " << e.what() << "\n";
    return 128 + interruptSignal();
  } catch (const std::exception& e) {
    std::cerr << "flexlink: failed: " << e.what() << "\n";
    return 1;
  }
}
