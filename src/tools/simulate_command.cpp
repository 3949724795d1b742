// flexlink simulate (commands.hpp).
#include <sys/statvfs.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "animation.hpp"
#include "commands.hpp"
#include "flexlink/flexlink.hpp"
#include "formatting.hpp"
#include "loaded_arm.hpp"
#include "output.hpp"

namespace flexlink::tools {

namespace {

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

}  // namespace

int simulateCommand(const Arguments& a) {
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
  if (a.options.count("--q0")) request.q0 = vectorOption(a, "--q0", N, ',', n);
  if (a.options.count("--qd0")) request.qd0 = vectorOption(a, "--qd0", N, ',', n);
  const std::string format = option(a, "--format", "csv");
  if (format != "csv" && format != "json")
    throw InputError("--format: expected csv or json, got '" + format + "'");
  Scenario s;
  try {  // the scenario after the options, checked as a run will check it
    s = runner::resolveScenario(file, n, N, request);
  } catch (const InvalidParameter& e) {
    throw InputError(std::string("flexlink simulate: ") + e.what());
  }
  const std::string output = option(a, "--output"), plotPath = option(a, "--plot"),
                    animatePath = option(a, "--animate");
  if (!animatePath.empty()) {
    const std::string ext = std::filesystem::path(animatePath).extension().string();
    if (ext != ".html" && ext != ".htm")
      throw InputError("--animate " + animatePath + ": the page must end in .html");
    std::error_code e1, e2, e3;
    const auto page = std::filesystem::weakly_canonical(animatePath, e1);
    if ((!output.empty() && output != "-" &&
         page == std::filesystem::weakly_canonical(output, e2)) ||
        (!plotPath.empty() && page == std::filesystem::weakly_canonical(plotPath, e3)))
      throw InputError("--animate names the same file as -o or --plot: " + animatePath);
  }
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
  OutputFile csv(output.empty() ? "-" : output, file.inputs, "-o");
  std::unique_ptr<OutputFile> plotFile;
  std::unique_ptr<PrivateDirectory> plotDirectory;
  std::unique_ptr<TemporaryPath> plotData;
  std::ofstream plotStream;
  std::unique_ptr<OutputFile> animateFile;
  if (!animatePath.empty())
    animateFile = std::make_unique<OutputFile>(animatePath, file.inputs, "--animate");
  if (!plotPath.empty()) {
    std::vector<std::string> inputs = file.inputs;
    if (!output.empty() && output != "-") inputs.push_back(output);
    plotFile = std::make_unique<OutputFile>(plotPath, inputs, "--plot");
  }
  if (plotFile || animateFile) {  // (the samples decimated to at most kPlotRows, for both)
    plotDirectory = std::make_unique<PrivateDirectory>();
    plotData = std::make_unique<TemporaryPath>(plotDirectory->file("data.csv"));
    plotStream.open(plotData->path());
  }
  std::vector<std::string> columns = {"t"};
  const std::vector<std::string> names = loaded.coordinateNames();
  for (int k = 0; k < N; ++k) columns.push_back(names[static_cast<std::size_t>(k)]);
  for (int k = 0; k < N; ++k) columns.push_back("d" + names[static_cast<std::size_t>(k)]);
  columns.insert(columns.end(), {"tip_x", "tip_y", "energy"});
  for (int i = 0; i < n; ++i) columns.push_back("u" + std::to_string(i + 1));
  for (int i = 0; i < n; ++i) columns.push_back("tip_deflection" + std::to_string(i + 1));
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  header += "\n";
  if (format == "json") {
    const Json meta = {
        {"arm", file.name}, {"scenario", s.name}, {"model", modelName(arm)}, {"columns", columns}};
    const std::string text = meta.dump(-1, ' ', false, Json::error_handler_t::replace);
    csv.stream() << text.substr(0, text.size() - 1) << ",\"data\": [";
  } else {
    csv.stream() << header;
  }
  if (plotData) plotStream << header;
  constexpr double kPlotRows = 10000;  // gnuplot needs no more to draw a run
  SampleWriter recorder(csv.stream(), format == "json", plotData ? &plotStream : nullptr,
                        static_cast<long>(std::ceil(rows / kPlotRows)),
                        s.cvode.startTime + s.duration);
  int status = 0;
  std::string failure;
  endSetup();  // from here a signal stops the run cleanly, its samples so far kept
  const auto start = std::chrono::steady_clock::now();
  try {
    loaded.run(request, recorder);
    if (recorder.stopped) throwIfInterrupted();  // (stopped inside the integration)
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
  const std::string writeError = recorder.finish();
  if (!writeError.empty() && failure.empty()) {
    failure = writeError;
    status = 1;
  }
  if (format == "json") csv.stream() << "\n]}\n";
  csv.commit();  // also after a failure or an interrupt: the samples so far
  const bool conservative =
      arm.damping().cwiseAbs().maxCoeff() == 0.0 && !s.motion && !s.controller &&
      (!loaded.elastic() || (loaded.elastic()->jointDamping().cwiseAbs().maxCoeff() == 0.0 &&
                             loaded.elastic()->frictionViscous().cwiseAbs().maxCoeff() == 0.0 &&
                             loaded.elastic()->frictionCoulomb().cwiseAbs().maxCoeff() == 0.0)) &&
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
  if (const std::string outside = runner::validityWarning(arm.model(), recorder);
      !outside.empty() && status != 128 + interruptSignal())
    std::fprintf(stderr, "flexlink: warning: %s\n", outside.c_str());
  if (status == 1) {
    std::fprintf(stderr, "flexlink: the run failed: %s (samples up to then were written)\n",
                 failure.c_str());
  } else if (status != 0) {
    std::fprintf(stderr,
                 "flexlink: %s at t = %.6g s: partial run, the %zu samples so far were written\n",
                 failure.c_str(), recorder.stopped ? recorder.failureTime : recorder.lastTime(),
                 recorder.size());
    return status;
  }
  if (plotData) plotStream.close();
  if (animateFile && recorder.size() > 1) {
    RecordedRun recorded = readRecordedRun(plotData->path(), loaded.coordinateNames());
    recorded.q = loaded.linkColumns(recorded.q);
    animateFile->stream() << animationPage(
        {armFrames(arm, recorded, "scenario " + s.name)},
        (file.name.empty() ? std::string("flexlink") : file.name) + ": scenario " + s.name);
    animateFile->commit();
    std::fprintf(stderr, "flexlink: animation written to %s\n", animatePath.c_str());
  }
  if (plotFile && recorder.size() > 1) {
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

}  // namespace flexlink::tools
