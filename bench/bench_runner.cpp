// The Fig. 9 run as `flexlink simulate` and the Python module run it: the example arm file read
// and dispatched to its fixed-size type by the tools' runner (src/tools/loaded_arm.hpp), the
// samples (tip, deflections, energy every 10 ms) to arrays. Against BM_RK4_PaperRun in the same
// process; the CLI adds the formatting of its 201 CSV rows. Built when the tools are.
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include "loaded_arm.hpp"

extern char** environ;

namespace {

void runFig9(benchmark::State& s, const std::vector<flexlink::tools::Override>& overrides) {
  const auto arm = flexlink::tools::LoadedArm::fromFile(
      std::string(FLEXLINK_SOURCE_DIR) + "/examples/de_luca_siciliano_1991.yaml", true, "fig9",
      overrides);
  flexlink::tools::RunRequest request;
  request.scenario = "fig9";
  request.outputStep = 1e-2;
  flexlink::tools::RunResult result;
  result.links = arm->links();
  result.coordinates = arm->coordinates();
  double wall = 0.0;
  for (auto _ : s) {
    arm->run(request, result);
    wall += result.wallSeconds;
    benchmark::DoNotOptimize(result.energy.back());
  }
  if (!result.failure.empty()) s.SkipWithError(result.failure.c_str());
  s.counters["fixed_size"] = result.fixedSize.empty() ? 0.0 : 1.0;
  s.counters["samples"] = static_cast<double>(result.time.size());
  // the integration wall time the CLI reports, per run
  s.counters["integration_ms"] = 1e3 * wall / static_cast<double>(s.iterations());
}
void BM_CLI_Fig9(benchmark::State& s) { runFig9(s, {}); }
// The same paper-length run (RK4, 2 modes per link) under the other two models.
void BM_CLI_Fig9_Nonlinear(benchmark::State& s) { runFig9(s, {{"model", "nonlinear"}}); }
void BM_CLI_Fig9_GeometricallyExact(benchmark::State& s) {
  runFig9(s, {{"model", "geometrically_exact"}});
}
/// Runs `args` as a process (stdout to /dev/null): its stderr, or "" if it could not run or failed.
std::string runProcess(const std::vector<std::string>& args) {
  int pipeEnds[2];
  if (pipe(pipeEnds) != 0) return "";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipeEnds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipeEnds[0]);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(pipeEnds[1]);
  std::string err;
  char buffer[4096];
  for (ssize_t n; (n = read(pipeEnds[0], buffer, sizeof buffer)) > 0;)
    err.append(buffer, static_cast<std::size_t>(n));
  close(pipeEnds[0]);
  int status = 0;
  if (spawned != 0 || waitpid(pid, &status, 0) != pid || !WIFEXITED(status) ||
      WEXITSTATUS(status) != 0)
    return "";
  return err;
}

// The CLI as users run it, a process of the CLI this build made: 20 s of Fig. 9 (ten paper runs
// of 2 s: against 10 x BM_RK4_PaperRun), samples every 10 ms, the CSV to /dev/null. The time is
// the whole process (start, reading the arm file, setup, run, exit); integration_ms is the
// integration wall time the CLI reports (mean; best_integration_ms the best launch).
void BM_CLI_Process_Fig9_20s(benchmark::State& s) {
  const std::vector<std::string> args = {
      FLEXLINK_CLI_BINARY,
      "simulate",
      std::string(FLEXLINK_SOURCE_DIR) + "/examples/de_luca_siciliano_1991.yaml",
      "--scenario",
      "fig9",
      "--duration",
      "20",
      "--output-step",
      "0.01",
      "-o",
      "/dev/null"};
  double total = 0.0, best = std::numeric_limits<double>::infinity();
  for (auto _ : s) {
    const std::string err = runProcess(args);
    const std::size_t at = err.find("wall ");
    double ms = 0.0;
    if (at == std::string::npos || std::sscanf(err.c_str() + at, "wall %lf ms", &ms) != 1) {
      s.SkipWithError(("the CLI failed or said no wall time: " + err).c_str());
      break;
    }
    total += ms;
    best = std::min(best, ms);
  }
  s.counters["integration_ms"] = total / static_cast<double>(std::max<long>(1, s.iterations()));
  s.counters["best_integration_ms"] = best;
}

BENCHMARK(BM_CLI_Fig9)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CLI_Process_Fig9_20s)->Unit(benchmark::kMillisecond)->Iterations(12);
BENCHMARK(BM_CLI_Fig9_Nonlinear)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CLI_Fig9_GeometricallyExact)->Unit(benchmark::kMicrosecond);

}  // namespace
