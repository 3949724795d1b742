// Setup cost (Arm construction: roots, quadrature, the expansion of B, kernel slots) for arms a
// controller might rebuild when its payload changes, and the paper's run without recording
// (beside BM_RK4_PaperRun, which records every 10 ms into a Trajectory).
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "flexlink/flexlink.hpp"
#include "flexlink/simulate/paper_runs.hpp"
#include "flexlink/simulate/rk4.hpp"

using namespace flexlink;

namespace {

ArmParameters repeatedPaperLink(int links, int modes) {
  ArmParameters p = deLucaSiciliano1991Arm(modes);
  p.links.resize(static_cast<std::size_t>(links), p.links.front());
  return p;
}

void BM_Setup_2x2(benchmark::State& s) {
  const ArmParameters p = deLucaSiciliano1991Arm();
  for (auto _ : s) {
    const Arm<2, 2> arm(p);
    benchmark::DoNotOptimize(arm.stiffness().data());
  }
}
void setupDynamic(benchmark::State& s, int links, int modes) {
  const ArmParameters p = repeatedPaperLink(links, modes);
  for (auto _ : s) {
    const DynamicArm arm(p);
    benchmark::DoNotOptimize(arm.stiffness().data());
  }
  s.counters["N"] = links * (modes + 1);
}
void BM_Setup_3x5(benchmark::State& s) { setupDynamic(s, 3, 5); }
void BM_Setup_6x5(benchmark::State& s) { setupDynamic(s, 6, 5); }

/// A recorder that keeps nothing (the integrator's interface of trajectory.hpp).
struct NoRecording {
  IntegratorStats stats;
  double wallSeconds = 0.0;
  double lastTime = 0.0;
  void clear() { stats = {}; }
  void reserve(std::size_t) {}
  template <class ArmT, class Q, class V, class U>
  void record(const ArmT&, double t, const Eigen::MatrixBase<Q>&, const Eigen::MatrixBase<V>&,
              const Eigen::MatrixBase<U>&) {
    lastTime = t;
  }
};

void BM_RK4_PaperRun_NoRecording(benchmark::State& s) {
  static const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  const PaperRun run = paperRuns()[4];  // fig9, as BM_RK4_PaperRun
  const auto input = run.input();
  NoRecording out;
  Rk4Options o;
  o.outputStep = 1e-2;
  for (auto _ : s) {
    simulateRk4(arm, run.q0, Arm<2, 2>::Vector::Zero(), input, o, out);
    benchmark::DoNotOptimize(out.lastTime);
  }
  s.counters["realtime_factor"] = benchmark::Counter(
      out.lastTime * static_cast<double>(s.iterations()), benchmark::Counter::kIsRate);
}

}  // namespace

BENCHMARK(BM_Setup_2x2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Setup_3x5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Setup_6x5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RK4_PaperRun_NoRecording)->Unit(benchmark::kMicrosecond);
