// Shared pieces of the benchmarks: state pools drawn before timing, allocation counting.
#pragma once

#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "../tests/counting_allocator.hpp"

namespace flexlink::bench {

/// Times `body(i)` over a pool of precomputed inputs, reporting allocs_per_call.
template <class Body>
void timeLoop(benchmark::State& state, std::size_t poolSize, Body&& body) {
  std::size_t i = 0;
  const long before = flexlink::test::allocationCount();
  for (auto _ : state) {
    body(i);
    i = (i + 1 == poolSize) ? 0 : i + 1;
  }
  const long after = flexlink::test::allocationCount();
  state.counters["allocs_per_call"] = benchmark::Counter(static_cast<double>(after - before) /
                                                         static_cast<double>(state.iterations()));
}

template <class Vector>
std::vector<Vector> randomStates(int links, int size, double deflection, double rate, unsigned seed,
                                 std::size_t count = 256) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::vector<Vector> out;
  for (std::size_t k = 0; k < count; ++k) {
    Vector v(size);
    for (int j = 0; j < size; ++j) v(j) = (j < links ? rate * 3.0 : deflection) * unit(rng);
    out.push_back(v);
  }
  return out;
}

}  // namespace flexlink::bench
