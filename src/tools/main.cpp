// flexlink: command-line simulator of planar flexible arms described in YAML.
//   flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]
//   flexlink simulate ARM.yaml [--scenario NAME] [-o OUT.csv] [--plot FILE]
//            [--integrator rk4|cvode] [--dt S] [--duration S] [--rtol R --atol A]
//   flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]
// Exit codes: 0 success, 2 bad usage or bad input file, 1 failure during a run.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "arm_file.hpp"
#include "flexlink/flexlink.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "output.hpp"

using namespace flexlink;
using namespace flexlink::tools;
using Json = nlohmann::ordered_json;

namespace {

constexpr const char* kUsage =
    R"(flexlink - closed-form dynamics of planar flexible arms (De Luca & Siciliano 1991)

Usage:
  flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]
  flexlink simulate ARM.yaml [--scenario NAME] [-o OUT.csv] [--plot FILE]
                    [--integrator rk4|cvode] [--dt S] [--duration S] [--rtol R --atol A]
  flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]
  flexlink --help | --version | COMMAND --help

Exit codes: 0 success, 2 bad usage or bad input file, 1 failure during a run.
)";

constexpr const char* kModesHelp =
    R"(flexlink modes ARM.yaml [--format table|json|csv] [--plot FILE] [--samples N]

Clamped-mass modes of every link (paper Sec. IV): beta, omega, frequency, phi(l), phi'(l),
v, w, stiffness, and the boundary values M_L, J_L, MD each link's modes were computed with.
  --format F    table (default), json or csv, on stdout
  --plot FILE   draw the mode shapes phi_ij(x) against x/l_i (.png or .svg)
  --samples N   points per link in the plot (default 201)
)";

constexpr const char* kSimulateHelp = R"(flexlink simulate ARM.yaml [options]

Runs a scenario of the arm file and writes the CSV
  t,theta1..thetan,delta1_1..deltan_mn,dtheta1..,ddelta1_1..,tip_x,tip_y,energy
(SI units, full double precision); prints a summary on stderr.
  --scenario NAME        scenario of the file (default: the file's default_scenario)
  -o, --output FILE      CSV file (default: stdout)
  --plot FILE            draw deflections, joint angles and tip path (.png or .svg)
  --integrator rk4|cvode override the scenario's integrator
  --dt S                 RK4 step [s]
  --duration S           simulated time [s]
  --rtol R, --atol A     CVODE tolerances
)";

constexpr const char* kEvalHelp =
    R"(flexlink eval ARM.yaml --q V --qd V [--format json|table] [--scenario NAME]

Evaluates the model at one state (V: N comma-separated numbers, N = n + sum m_i) and prints
B, h, K (its diagonal), D, the tip position and the energy. D is the scenario's damping.
)";

struct Arguments {
  std::string command, file;
  std::map<std::string, std::string> options;
  bool help = false;
};

Arguments parse(int argc, char** argv) {
  Arguments a;
  const std::map<std::string, std::set<std::string>> allowed = {
      {"modes", {"--format", "--plot", "--samples"}},
      {"simulate",
       {"--scenario", "--output", "--plot", "--integrator", "--dt", "--duration", "--rtol",
        "--atol"}},
      {"eval", {"--q", "--qd", "--format", "--scenario"}}};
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
      if (!allowed.at(a.command).count(arg))
        throw InputError("flexlink " + a.command + ": unknown option " + arg);
      if (i + 1 >= argc)
        throw InputError("flexlink " + a.command + ": option " + arg + " needs a value");
      a.options[arg] = argv[++i];
    } else if (a.file.empty()) {
      a.file = arg;
    } else {
      throw InputError("flexlink " + a.command + ": unexpected argument '" + arg + "'");
    }
  }
  if (!a.help && a.file.empty()) throw InputError("flexlink " + a.command + ": missing ARM.yaml");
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
  } catch (const std::exception&) {
    throw InputError("option " + name + ": expected a positive number, got '" + it->second + "'");
  }
}

std::string option(const Arguments& a, const std::string& name, const std::string& fallback = "") {
  const auto it = a.options.find(name);
  return it == a.options.end() ? fallback : it->second;
}

Eigen::VectorXd vectorOption(const Arguments& a, const std::string& name, int size) {
  const auto it = a.options.find(name);
  if (it == a.options.end()) throw InputError("flexlink eval: missing " + name);
  std::vector<double> values;
  std::stringstream in(it->second);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      values.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(values.back())) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw InputError("option " + name + ": '" + item + "' is not a finite number");
    }
  }
  if (static_cast<int>(values.size()) != size) {
    throw InputError("option " + name + ": expected " + std::to_string(size) +
                     " comma-separated numbers, got " + std::to_string(values.size()));
  }
  return Eigen::Map<Eigen::VectorXd>(values.data(), size);
}

DynamicArm buildArm(const ArmFile& file, const Damping& damping) {
  ArmParameters p = file.arm;
  p.damping = damping;
  try {
    return DynamicArm(p);
  } catch (const InvalidParameter& e) {
    throw InputError(file.path + ": " + e.what());
  }
}

std::string coordinateName(const DynamicArm& arm, int k, bool rate) {
  if (k < arm.links()) return std::string(rate ? "dtheta" : "theta") + std::to_string(k + 1);
  const int link = arm.linkOfCoordinate(k);
  return std::string(rate ? "ddelta" : "delta") + std::to_string(link + 1) + "_" +
         std::to_string(k - arm.offset(link) + 1);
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

int modes(const Arguments& a) {
  const ArmFile file = readArmFile(a.file);
  const DynamicArm arm = buildArm(file, {});
  const std::string format = option(a, "--format", "table");
  if (format != "table" && format != "json" && format != "csv")
    throw InputError("--format: expected table, json or csv, got '" + format + "'");
  const double samplesValue = numberOption(a, "--samples", 201);
  if (samplesValue != std::floor(samplesValue) || samplesValue < 2)
    throw InputError("--samples: expected a whole number >= 2");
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
    std::cout << Json{{"links", links}}.dump(2) << "\n";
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
  if (a.options.count("--plot")) {
    const std::string out = a.options.at("--plot");
    const int samples = static_cast<int>(samplesValue);
    const std::string csv = out + ".data.csv";
    std::vector<Panel> panels;
    writeAtomically(csv, [&](std::ostream& o) {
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
    });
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
    try {
      plotPanels(csv, panels, "Clamped-mass mode shapes", out,
                 std::min(2, static_cast<int>(panels.size())));
    } catch (...) {
      std::filesystem::remove(csv);
      throw;
    }
    std::filesystem::remove(csv);
    std::cerr << "flexlink: mode shapes drawn to " << out << "\n";
  }
  return 0;
}

int simulate(const Arguments& a) {
  const ArmFile file = readArmFile(a.file);
  if (file.scenarios.empty()) throw InputError(file.path + ": the file defines no scenarios");
  Scenario s = file.scenario(option(a, "--scenario"));
  if (a.options.count("--integrator")) {
    const std::string i = a.options.at("--integrator");
    if (i != "rk4" && i != "cvode")
      throw InputError("--integrator: expected rk4 or cvode, got '" + i + "'");
    s.integrator = i == "rk4" ? Scenario::Integrator::Rk4 : Scenario::Integrator::Cvode;
  }
  s.step = numberOption(a, "--dt", s.step);
  s.duration = numberOption(a, "--duration", s.duration);
  s.cvode.duration = s.duration;
  s.cvode.relativeTolerance = numberOption(a, "--rtol", s.cvode.relativeTolerance);
  s.cvode.absoluteTolerance = numberOption(a, "--atol", s.cvode.absoluteTolerance);
  if (a.options.count("--plot")) {
    const std::string ext = std::filesystem::path(a.options.at("--plot")).extension().string();
    if (ext != ".png" && ext != ".svg")
      throw InputError("--plot: the file must end in .png or .svg");
  }
  const DynamicArm arm = buildArm(file, s.damping);
  const int n = arm.links(), N = arm.coordinates();
  const TorqueProfile<Eigen::Dynamic> torque =
      s.torque ? *s.torque : TorqueProfile<Eigen::Dynamic>::constant(Eigen::VectorXd::Zero(n));
  Trajectory<DynamicArm> tr;
  int status = 0;
  std::string failure;
  try {
    if (s.integrator == Scenario::Integrator::Rk4) {
      Rk4Options o;
      o.step = s.step;
      o.duration = s.duration;
      o.outputStep = s.outputStep;
      simulateRk4(arm, s.q0, s.qd0, torque, o, tr);
    } else {
      simulateCvode(arm, s.q0, s.qd0, torque, s.cvode, tr, torque.discontinuities());
    }
  } catch (const IntegrationError& e) {
    failure = e.what();
    status = 1;
  } catch (const InvalidParameter& e) {
    throw InputError(std::string("scenario ") + s.name + ": " + e.what());
  }
  auto writeCsv = [&](std::ostream& o) {
    o << "t";
    for (int k = 0; k < N; ++k) o << "," << coordinateName(arm, k, false);
    for (int k = 0; k < N; ++k) o << "," << coordinateName(arm, k, true);
    o << ",tip_x,tip_y,energy\n";
    o << std::setprecision(17);
    for (std::size_t k = 0; k < tr.size(); ++k) {
      o << tr.time[k];
      for (int i = 0; i < N; ++i) o << "," << tr.q[k](i);
      for (int i = 0; i < N; ++i) o << "," << tr.qd[k](i);
      o << "," << tr.tip[k](0) << "," << tr.tip[k](1) << "," << tr.energy[k] << "\n";
    }
  };
  const std::string output = option(a, "--output");
  if (!output.empty()) {
    writeAtomically(output, writeCsv);
  } else {
    writeCsv(std::cout);
  }
  const bool conservative =
      arm.damping().cwiseAbs().maxCoeff() == 0.0 &&
      (!s.torque || torque.kind() == TorqueProfile<Eigen::Dynamic>::Kind::Constant) &&
      (!s.torque || torque(0.0).cwiseAbs().maxCoeff() == 0.0);
  std::fprintf(
      stderr,
      "flexlink: scenario %s, integrator %s, %ld steps, %ld RHS evaluations, wall %.3f ms, "
      "%s %.3e, %zu samples%s%s\n",
      s.name.c_str(), s.integrator == Scenario::Integrator::Rk4 ? "rk4" : "cvode", tr.stats.steps,
      tr.stats.rhsEvaluations, tr.wallSeconds * 1e3,
      conservative ? "relative energy drift" : "relative energy change (damped or forced)",
      tr.relativeEnergyDrift(), tr.size(), output.empty() ? "" : " written to ", output.c_str());
  if (status != 0) {
    std::fprintf(stderr, "flexlink: the run failed: %s (samples up to then were written)\n",
                 failure.c_str());
  }
  if (a.options.count("--plot") && tr.size() > 1) {
    const std::string plot = a.options.at("--plot");
    std::string csv = output;
    if (csv.empty()) {
      csv = plot + ".data.csv";
      writeAtomically(csv, writeCsv);
    }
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
    try {
      plotPanels(csv, panels,
                 (file.name.empty() ? std::string("flexlink") : file.name) + ": scenario " + s.name,
                 plot, 2);
    } catch (...) {
      if (output.empty()) std::filesystem::remove(csv);
      throw;
    }
    if (output.empty()) std::filesystem::remove(csv);
    std::fprintf(stderr, "flexlink: plot drawn to %s\n", plot.c_str());
  }
  return status;
}

int evaluate(const Arguments& a) {
  const ArmFile file = readArmFile(a.file);
  Damping damping;
  if (!file.scenarios.empty()) damping = file.scenario(option(a, "--scenario")).damping;
  const DynamicArm arm = buildArm(file, damping);
  const Eigen::VectorXd q = vectorOption(a, "--q", arm.coordinates());
  const Eigen::VectorXd qd = vectorOption(a, "--qd", arm.coordinates());
  const std::string format = option(a, "--format", "json");
  if (format != "json" && format != "table")
    throw InputError("--format: expected json or table, got '" + format + "'");
  const Eigen::MatrixXd B = inertia(arm, q);
  const Eigen::VectorXd h = bias(arm, q, qd);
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

}  // namespace

int main(int argc, char** argv) {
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
                                              : kEvalHelp);
      return 0;
    }
    if (a.command == "modes") return modes(a);
    if (a.command == "simulate") return simulate(a);
    return evaluate(a);
  } catch (const InputError& e) {
    std::cerr << "flexlink: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flexlink: failed: " << e.what() << "\n";
    return 1;
  }
}
