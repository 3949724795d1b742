// flexlink modes (commands.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "flexlink/flexlink.hpp"
#include "formatting.hpp"
#include "loaded_arm.hpp"
#include "output.hpp"

namespace flexlink::tools {

namespace {

/// The held posture's torques and the arm-level modes there, held (joints or motors clamped)
/// and free.
struct ModesAt {
  Eigen::VectorXd torque, clampedHz, freeHz;
};

/// Arm-level modes at the configurations of --arm-at or --arm-sweep (radians, or "deg"): of the
/// rigid-joint arm with its joints clamped and free, or with elastic joints (`elastic`) with
/// its motors clamped and free.
int armModesReport(const Arguments& a, const ArmFile& file, int n, bool gravity, bool elastic,
                   const std::function<ModesAt(const Eigen::VectorXd&)>& modesAt,
                   const std::string& format) {
  std::vector<Eigen::VectorXd> configurations;
  if (a.options.count("--arm-at") && a.options.count("--arm-sweep"))
    throw InputError("flexlink modes: give --arm-at or --arm-sweep, not both");
  if (a.options.count("--arm-at")) {
    configurations.push_back(vectorOption(a, "--arm-at", n, ',', -1));
  } else {
    const Eigen::VectorXd sweep = vectorOption(a, "--arm-sweep", 4, ':', -1);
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
  std::size_t clampedCount = 0, freeCount = 0;
  for (const Eigen::VectorXd& theta : configurations) {
    const ModesAt held = modesAt(theta);
    clampedCount = static_cast<std::size_t>(held.clampedHz.size());
    freeCount = static_cast<std::size_t>(held.freeHz.size());
    rows.push_back({{"theta", vectorJson(theta)},
                    {"theta_deg", vectorJson(theta * (180.0 / M_PI))},
                    {"holding_torque", vectorJson(held.torque)},
                    {"clamped_hz", vectorJson(held.clampedHz)},
                    {"free_hz", vectorJson(held.freeHz)}});
  }
  if (format == "json") {
    std::cout << Json{{"arm", file.name},
                      {"clamped", elastic ? "motors" : "joints"},
                      {"configurations", rows}}
                     .dump(2, ' ', false, Json::error_handler_t::replace)
              << "\n";
    return 0;
  }
  if (format == "csv") {
    std::cout << std::setprecision(12);
    for (int i = 0; i < n; ++i) std::cout << (i ? "," : "") << "theta" << i + 1;
    for (std::size_t k = 0; k < clampedCount; ++k) std::cout << ",clamped" << k + 1 << "_hz";
    for (std::size_t k = 0; k < freeCount; ++k) std::cout << ",free" << k + 1 << "_hz";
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
              gravity ? " at the gravity-loaded equilibrium" : "");
  const char* held = elastic ? "motors" : "joints";
  std::printf("  (negative: unstable, -sqrt(-w^2)/2pi; %s free: torques held)\n\n", held);
  std::string header;
  for (int i = 0; i < n; ++i) header += "  theta" + std::to_string(i + 1) + "[rad]";
  std::printf("%s  | %s clamped%*s| %s free\n", header.c_str(), held,
              std::max(0, 10 * static_cast<int>(clampedCount) - 14), "", held);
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

}  // namespace

int modesCommand(const Arguments& a) {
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
    if (file.elasticJoints()) {  // the motors held at the posture's angles, or free
      const ElasticJointArm<DynamicArm> elastic = [&] {
        try {
          return ElasticJointArm<DynamicArm>(file.arm);
        } catch (const Error& e) {
          throw InputError(file.located(e.what()));
        }
      }();
      return armModesReport(
          a, file, arm.links(), arm.hasGravity(), true,
          [&](const Eigen::VectorXd& theta) {
            const auto eq = holdingEquilibrium(elastic, theta);
            return ModesAt{eq.u, armModes(elastic, eq.q, true).frequencyHz,
                           armModes(elastic, eq.q, false).frequencyHz};
          },
          format);
    }
    return armModesReport(
        a, file, arm.links(), arm.hasGravity(), false,
        [&](const Eigen::VectorXd& theta) {
          const runner::HeldModes held = runner::heldModes(arm, theta, true);
          return ModesAt{held.equilibrium.u, held.clamped.frequencyHz, held.free.frequencyHz};
        },
        format);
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
      if (arm.isFlexible(i)) {
        const DynamicModeSet& set = arm.modeSet(i);
        for (int j = 0; j < set.count(); ++j) {
          link["modes"].push_back({{"beta", set.beta()(j)},
                                   {"omega", set.omega()(j)},
                                   {"frequency_hz", set.omega()(j) / (2 * M_PI)},
                                   {"phi_tip", set.tipValue()(j)},
                                   {"dphi_tip", set.tipSlope()(j)},
                                   {"v", set.v()(j)},
                                   {"w", set.w()(j)},
                                   {"stiffness", set.stiffness()(j, j)}});
        }
        link["z"] = matrixJson(set.z());
      }
      links.push_back(link);
    }
    std::cout << Json{{"model", modelName(arm)}, {"links", links}}.dump(
                     2, ' ', false, Json::error_handler_t::replace)
              << "\n";
  } else if (format == "csv") {
    std::cout << "link,mode,beta,omega,frequency_hz,phi_tip,dphi_tip,v,w,stiffness,boundary_mass,"
                 "boundary_inertia,boundary_first_moment\n";
    std::cout << std::setprecision(17);
    for (int i = 0; i < arm.links(); ++i) {
      if (arm.isFlexible(i)) {
        const DynamicModeSet& set = arm.modeSet(i);
        for (int j = 0; j < set.count(); ++j) {
          std::cout << i + 1 << "," << j + 1 << "," << set.beta()(j) << "," << set.omega()(j) << ","
                    << set.omega()(j) / (2 * M_PI) << "," << set.tipValue()(j) << ","
                    << set.tipSlope()(j) << "," << set.v()(j) << "," << set.w()(j) << ","
                    << set.stiffness()(j, j) << "," << arm.boundary(i).mass << ","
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
      if (!arm.isFlexible(i)) {
        std::printf("  rigid (no modes)\n");
        continue;
      }
      const DynamicModeSet& set = arm.modeSet(i);
      std::printf("  %4s %12s %12s %10s %10s %10s %10s %10s %12s\n", "mode", "beta [1/m]",
                  "omega[rad/s]", "f [Hz]", "phi(l)", "phi'(l)", "v [kg]", "w [kg m]", "k [N/m]");
      for (int j = 0; j < set.count(); ++j) {
        std::printf("  %4d %12.6f %12.6f %10.5f %10.4f %10.4f %10.6f %10.6f %12.6g\n", j + 1,
                    set.beta()(j), set.omega()(j), set.omega()(j) / (2 * M_PI), set.tipValue()(j),
                    set.tipSlope()(j), set.v()(j), set.w()(j), set.stiffness()(j, j));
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
            o << "," << arm.modeSet(i).shape(j).value(xi * arm.link(i).length);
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

}  // namespace flexlink::tools
