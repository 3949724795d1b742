// The Fig. 9 run as `flexlink simulate` and the Python module run it: the example arm file read
// and dispatched to its fixed-size type by the tools' runner (src/tools/loaded_arm.hpp), the
// samples (tip, deflections, energy every 10 ms) to arrays. Against BM_RK4_PaperRun in the same
// process; the CLI adds the formatting of its 201 CSV rows. Built when the tools are.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "loaded_arm.hpp"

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
BENCHMARK(BM_CLI_Fig9)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CLI_Fig9_Nonlinear)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CLI_Fig9_GeometricallyExact)->Unit(benchmark::kMicrosecond);

}  // namespace
