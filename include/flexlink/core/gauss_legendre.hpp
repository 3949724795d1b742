/// \file
/// Gauss-Legendre rules on [-1, 1] (20 points for the modal integrals, 8 for the panels of the
/// geometrically exact model), computed once by Newton's method on the Legendre polynomial
/// (three-term recurrence; Abramowitz & Stegun 25.4.29 for the
/// weights). It replaces Boost.Math's tabulated rule, whose header alone added about 5.7 s of
/// parsing to every translation unit that includes a mode set (docs/architecture.md, "Compile
/// time"); tests/test_mode_set.cpp checks the two rules agree to 1e-15.
#pragma once

#include <array>
#include <cmath>

namespace flexlink {

/// Nodes and weights of the Points-point rule: the positive half of the symmetric rule,
/// ascending (each node x stands for +x and -x with the same weight; Points is even, so no node
/// is 0).
template <int Points>
struct GaussLegendre {
  static_assert(Points >= 2 && Points % 2 == 0, "an even number of points");
  static constexpr int points = Points;
  static constexpr int half = points / 2;
  std::array<double, half> abscissa{};
  std::array<double, half> weight{};

  /// The rule (computed on first use, then shared).
  static const GaussLegendre& rule() {
    static const GaussLegendre computed = compute();
    return computed;
  }

 private:
  // (in long double, so the weights round correctly to double)
  static GaussLegendre compute() {
    GaussLegendre r;
    const long double pi = std::acos(-1.0L);
    for (int i = 0; i < half; ++i) {  // the (i+1)-th largest root, stored at half - 1 - i
      long double x = std::cos(pi * (i + 0.75L) / (points + 0.5L));
      long double derivative = 1.0L;
      for (int iteration = 0; iteration < 100; ++iteration) {
        long double p0 = 1.0L, p1 = x;  // P_0, P_1, then P_{k-1}, P_k
        for (int k = 2; k <= points; ++k) {
          const long double p2 = ((2.0L * k - 1.0L) * x * p1 - (k - 1.0L) * p0) / k;
          p0 = p1;
          p1 = p2;
        }
        derivative = points * (x * p1 - p0) / (x * x - 1.0L);
        const long double step = p1 / derivative;
        x -= step;
        if (std::abs(step) <= 1e-19L) break;
      }
      const auto slot = static_cast<std::size_t>(half - 1 - i);
      r.abscissa[slot] = static_cast<double>(x);
      r.weight[slot] = static_cast<double>(2.0L / ((1.0L - x * x) * derivative * derivative));
    }
    return r;
  }
};

using GaussLegendre20 = GaussLegendre<20>;

}  // namespace flexlink
