// The command line of the flexlink CLI (command_line.hpp).
#include "command_line.hpp"

#include <cmath>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "nearest_name.hpp"
#include "output.hpp"
#include "sweep.hpp"

namespace flexlink::tools {

namespace {

constexpr const char* kUsage =
    R"(flexlink - closed-form dynamics of planar flexible arms (De Luca & Siciliano 1991)

Usage:
  flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]
                 [--arm-at RAD,.. | --arm-sweep J:FROM:TO:COUNT]
  flexlink simulate ARM.yaml [--scenario NAME] [-o OUT.csv] [--plot FILE]
                    [--integrator rk4|cvode] [--dt S] [--duration S] [--output-step S]
                    [--rtol R --atol A] [--animate VIEW.html]
  flexlink animate ARM.yaml RUN.csv [[ARM2.yaml] RUN2.csv ...] -o VIEW.html
                   [--frames T1,T2,.. -o STRIP.png|svg] [--points K] [--title TEXT]
  flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]
  flexlink fmu ARM.yaml -o ARM.fmu [--model first_order|nonlinear|geometrically_exact]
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
  --animate FILE         the deformed arm over time as a self-contained HTML page
                         (as flexlink animate)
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

Runs every case of a sweep (docs/cli.md "Sweeps": a grid or list of key-path overrides of the arm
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

constexpr const char* kAnimateHelp =
    R"(flexlink animate ARM.yaml RUN.csv [[ARM2.yaml] RUN2.csv ...] -o VIEW.html [options]

Plays the deformed arm of recorded runs (flexlink simulate's CSVs) in one self-contained HTML
page: the links drawn from the mode shapes and the recorded coordinates, hubs as rings, the
payload as a disc, the runs overlaid in colours with a legend, a time slider, play / pause and
speed, the time and the tip deflections. Each RUN.csv is drawn with the arm file before it
(e.g. the same arm under two models: ARM.yaml A.csv NONLINEAR.yaml B.csv). VIEW.html#t=0.5
opens at t = 0.5 s.
  -o, --output FILE  the page (.html), or with --frames the still (.png or .svg)
  --frames T1,T2,..  instead of the page, a strip of the arm at these times [s]
  --points K         points drawn per link (default 24, 2..100)
  --title TEXT       the page's title (default: the first arm's name)
  --set KEY=VALUE    applied to every arm file
Runs longer than 2000 samples are shown at 2000 evenly spaced ones; at most 8 runs.
)";

constexpr const char* kFmuHelp =
    R"(flexlink fmu ARM.yaml -o ARM.fmu [--model M] [--set KEY=VALUE ...]

Writes the arm as an FMI 2.0 FMU for Model Exchange and Co-Simulation (Simulink, OpenModelica,
Dymola, FMPy; docs/fmu.md): states theta, delta and their rates, inputs u1..un (joint torques,
N m), outputs tip_x, tip_y, tip_deflection1..n and energy, directional derivatives from the
analytic ones; Co-Simulation steps by RK4 at the parameter rk4_step (default 1 ms). The damping
is the default scenario's. The FMU carries its binary (linux64) and the arm file.
  -o, --output FILE  the FMU (.fmu); its stem is the model identifier
  --model M          the model (as --set model=M)
)";

}  // namespace

const char* usageText() { return kUsage; }

const char* helpText(const std::string& command) {
  return command == "modes"      ? kModesHelp
         : command == "simulate" ? kSimulateHelp
         : command == "sweep"    ? kSweepHelp
         : command == "animate"  ? kAnimateHelp
         : command == "fmu"      ? kFmuHelp
                                 : kEvalHelp;
}

Arguments parseArguments(int argc, char** argv) {
  Arguments a;
  const std::map<std::string, std::set<std::string>> allowed = {
      {"modes", {"--format", "--plot", "--samples", "--arm-at", "--arm-sweep", "--set"}},
      {"simulate",
       {"--scenario", "--output", "--plot", "--integrator", "--dt", "--duration", "--output-step",
        "--rtol", "--atol", "--q0", "--qd0", "--format", "--set", "--animate"}},
      {"animate", {"--output", "--frames", "--points", "--title", "--set"}},
      {"fmu", {"--output", "--model", "--set"}},
      {"eval", {"--q", "--qd", "--format", "--scenario", "--set"}},
      {"sweep", {"--output", "--jobs", "--shard", "--set"}}};
  if (argc < 2) throw InputError(std::string("missing command\n\n") + kUsage);
  a.command = argv[1];
  if (a.command == "--help" || a.command == "-h" || a.command == "--version") return a;
  if (!allowed.count(a.command))
    throw InputError("unknown command '" + a.command + "'" +
                     didYouMean(a.command, std::vector<std::string>{"modes", "simulate", "eval",
                                                                    "sweep", "animate", "fmu"}) +
                     "\n\n" + kUsage);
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
        throw InputError("flexlink " + a.command + ": unknown option " + arg +
                         didYouMean(arg, allowed.at(a.command)));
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
    } else if (a.command == "animate") {
      a.more.push_back(arg);
    } else {
      throw InputError("flexlink " + a.command + ": unexpected argument '" + arg + "'");
    }
  }
  if (!a.help && a.file.empty()) throw InputError("flexlink " + a.command + ": missing ARM.yaml");
  if (!a.help && a.command == "sweep" && a.second.empty())
    throw InputError("flexlink sweep: missing SWEEP.yaml");
  if (!a.help && a.command == "animate" && a.more.empty())
    throw InputError("flexlink animate: missing RUN.csv");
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

double rangedOption(const Arguments& a, const std::string& name, double fallback, double low,
                    double high) {
  const double v = numberOption(a, name, fallback);
  if (!(v >= low && v <= high)) {
    throw InputError("option " + name + ": expected a number in [" + formatLimit(low) + ", " +
                     formatLimit(high) + "] (docs/cli.md: limits of arm files), got '" +
                     a.options.at(name) + "'");
  }
  return v;
}

std::string option(const Arguments& a, const std::string& name, const std::string& fallback) {
  const auto it = a.options.find(name);
  return it == a.options.end() ? fallback : it->second;
}

Eigen::VectorXd vectorOption(const Arguments& a, const std::string& name, int size, char separator,
                             int angles) {
  const auto it = a.options.find(name);
  if (it == a.options.end()) throw InputError("flexlink " + a.command + ": missing " + name);
  std::vector<double> values;
  std::stringstream in(it->second);
  std::string item;
  while (std::getline(in, item, separator)) {
    const bool degrees = item.size() > 3 && item.compare(item.size() - 3, 3, "deg") == 0;
    const int k = static_cast<int>(values.size());
    if (degrees && angles >= 0 && k >= angles) {
      throw InputError("option " + name + ": entry " + std::to_string(k + 1) + " ('" + item +
                       "') is not a joint angle: 'deg' is for the first " + std::to_string(angles) +
                       " entries (the joints), deflections are in m");
    }
    try {
      std::size_t used = 0;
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

}  // namespace flexlink::tools
