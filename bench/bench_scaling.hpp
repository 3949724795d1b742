// The scaling cases of forward dynamics (N = n (1 + m), fixed sizes, by the automatic plan, the
// composite bodies and the table alone), one translation unit per link count
// (bench_scaling_<n>.cpp) so that the bench builds in parallel; the run-time-sized cases are in
// bench_flexlink.cpp.
#pragma once

#include <benchmark/benchmark.h>

#include <vector>

#include "bench_common.hpp"
#include "flexlink/flexlink.hpp"

namespace flexlink::bench {

/// The paper's link, hub and payload, repeated on `links` links with `modes` modes each.
inline ArmParameters scalingArm(int links, int modes) {
  ArmParameters p = deLucaSiciliano1991Arm(modes);
  p.links.resize(static_cast<std::size_t>(links), p.links.front());
  return p;
}

/// Positions for the scaling cases: drawn as randomStates draws them, keeping only those where
/// B(q) is positive definite (deflections of 0.02 in every mode make it indefinite at some
/// states of the longer arms, 51 of 256 at 3x5 and 187 at 6x5, where forward dynamics returns
/// NaN early).
template <class Vector, class ArmT>
std::vector<Vector> definiteStates(const ArmT& arm, unsigned seed) {
  const int L = arm.links(), N = arm.coordinates();
  std::vector<Vector> kept;
  for (unsigned draw = seed; kept.size() < 256; draw += 1000) {
    for (const Vector& q : randomStates<Vector>(L, N, 0.02, 1.0, draw)) {
      if (kept.size() < 256 && inertiaPositiveDefinite(arm, q)) kept.push_back(q);
    }
  }
  return kept;
}

/// Forward dynamics of Arm<L, M> by value (the automatic plan).
template <int L, int M>
void BM_ForwardDynamicsFixed(benchmark::State& s) {
  using A = Arm<L, M>;
  static const A arm(scalingArm(L, M));
  const auto q = definiteStates<typename A::Vector>(arm, 3);
  const auto qd = randomStates<typename A::Vector>(L, A::Traits::coordinates, 0.2, 1.0, 4);
  const typename A::JointVector u = A::JointVector::Constant(0.05);
  s.counters["N"] = A::Traits::coordinates;
  timeLoop(s, q.size(),
           [&](std::size_t i) { benchmark::DoNotOptimize(forwardDynamics(arm, q[i], qd[i], u)); });
}

/// The same arm evaluated by one plan (plan::Composite or plan::Table), through its workspace.
template <int L, int M, class Plan>
void BM_ForwardDynamicsPlan(benchmark::State& s) {
  using A = Arm<L, M>;
  static const A arm(scalingArm(L, M));
  ArmData<A, Plan> data = createData<Plan>(arm);
  const auto q = definiteStates<typename A::Vector>(arm, 3);
  const auto qd = randomStates<typename A::Vector>(L, A::Traits::coordinates, 0.2, 1.0, 4);
  const typename A::JointVector u = A::JointVector::Constant(0.05);
  s.counters["N"] = A::Traits::coordinates;
  timeLoop(s, q.size(), [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamics(arm, data, q[i], qd[i], u));
    benchmark::DoNotOptimize(data.qdd.data());
  });
}

}  // namespace flexlink::bench

// (Google Benchmark pastes the function's name into a variable name: unqualified names only.)
using flexlink::bench::BM_ForwardDynamicsFixed;
using flexlink::bench::BM_ForwardDynamicsPlan;

// Macro invocations without semicolons: kept out of clang-format, which cannot lay them out.
// clang-format off
#define FLEXLINK_SCALING(L, M) \
  BENCHMARK_TEMPLATE(BM_ForwardDynamicsFixed, L, M)->Name("BM_ForwardDynamics_" #L "x" #M);
#define FLEXLINK_PLAN(L, M) \
  BENCHMARK_TEMPLATE(BM_ForwardDynamicsPlan, L, M, flexlink::plan::Composite)->Name("BM_ForwardDynamics_" #L "x" #M "_Structured");
#define FLEXLINK_TABLE(L, M) \
  BENCHMARK_TEMPLATE(BM_ForwardDynamicsPlan, L, M, flexlink::plan::Table)->Name("BM_ForwardDynamics_" #L "x" #M "_TableOnly");
// The three cases of one size: by value, by the composite bodies, by the table.
#define FLEXLINK_SIZE(L, M) FLEXLINK_SCALING(L, M) FLEXLINK_PLAN(L, M) FLEXLINK_TABLE(L, M)
// clang-format on
