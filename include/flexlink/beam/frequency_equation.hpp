/// \file
/// The frequency equation det F(beta) = 0 of a clamped link with a tip body (eq. 21), and
/// its first m roots.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "flexlink/beam/boundary.hpp"
#include "flexlink/beam/mode_shape.hpp"
#include "flexlink/core/exception.hpp"
#include "flexlink/core/setup_linkage.hpp"

#if FLEXLINK_SETUP_DEFINITIONS
#include <boost/math/tools/roots.hpp>
#endif

namespace flexlink {

/// The 2x2 matrix F(s) of eq. (21) acting on the coefficients (A, R) of the cancellation-free
/// basis of mode_shape.hpp, s = beta l. Rows are the moment and shear conditions of eq. (16)
///   EI phi''(l)  = w^2 (J_L phi'(l) + MD phi(l)),
///   EI phi'''(l) = -w^2 (M_L phi(l) + MD phi'(l)),
/// divided by EI beta^2 and EI beta^3 and by positive row scales that keep entries O(1).
inline Eigen::Matrix2d frequencyMatrix(double s, const DimensionlessTip& tip) noexcept {
  const ClampedBasis b = ClampedBasis::at(s, 1.0);
  const double s2 = s * s;
  const double s3 = s2 * s;
  const double row0 = 1.0 / (1.0 + s3 * tip.j + s2 * std::abs(tip.d));
  const double row1 = 1.0 / (1.0 + s * tip.mu + s2 * std::abs(tip.d));
  Eigen::Matrix2d f;
  f(0, 0) = row0 * (b.u[2] - s3 * tip.j * b.u[1] - s2 * tip.d * b.u[0]);
  f(0, 1) = row0 * (b.w[2] - s3 * tip.j * b.w[1] - s2 * tip.d * b.w[0]);
  f(1, 0) = row1 * (b.u[3] + s * tip.mu * b.u[0] + s2 * tip.d * b.u[1]);
  f(1, 1) = row1 * (b.w[3] + s * tip.mu * b.w[0] + s2 * tip.d * b.w[1]);
  return f;
}

/// det F(s): continuous, O(1), nonzero at s = 0; its positive zeros are the beta_j l.
inline double frequencyDeterminant(double s, const DimensionlessTip& tip) noexcept {
  const Eigen::Matrix2d f = frequencyMatrix(s, tip);
  return f(0, 0) * f(1, 1) - f(0, 1) * f(1, 0);
}

/// The paper's transcendental equation (22) for (MD) = 0, in the original sin/sinh form,
/// divided by cosh(s) so that it stays finite; used to cross-check frequencyDeterminant.
inline double paperFrequencyEquation22(double s, double mu, double j) noexcept {
  const double sn = std::sin(s), cs = std::cos(s);
  const double th = std::tanh(s), sech = 1.0 / std::cosh(s);
  return (sech + cs) - mu * s * (sn - cs * th) - j * s * s * s * (sn + cs * th) +
         mu * j * s * s * s * s * (sech - cs);
}

/// Options of the root search.
struct RootSearchOptions {
  double firstGridPoint = 1e-4;  ///< smallest s examined
  double relativeStep = 0.05;    ///< grid step relative to s for small s
  double maximumStep = 0.1;      ///< grid step cap (root spacing tends to pi)
  int bits = 52;                 ///< toms748 tolerance in bits
};

/// The first `count` positive roots s_j = beta_j l of det F, in increasing order. Brackets
/// are found by scanning a grid whose step is `relativeStep * s` capped by `maximumStep` (the
/// spacing of consecutive roots tends to pi), and refined with Boost.Math toms748_solve.
FLEXLINK_SETUP_INLINE std::vector<double> frequencyRoots(int count, const DimensionlessTip& tip,
                                                         const RootSearchOptions& options = {})
#if FLEXLINK_SETUP_DEFINITIONS
{
  if (count < 0) {
    throw InvalidParameter("mode count must be non-negative, got " + std::to_string(count));
  }
  std::vector<double> roots;
  roots.reserve(static_cast<std::size_t>(count));
  auto f = [&tip](double s) { return frequencyDeterminant(s, tip); };
  double a = options.firstGridPoint;
  double fa = f(a);
  const double sLimit = 10.0 * (count + 2) * M_PI;
  while (static_cast<int>(roots.size()) < count) {
    const double b = a + std::min(options.maximumStep, options.relativeStep * a);
    const double fb = f(b);
    if (fb == 0.0) {
      roots.push_back(b);
      a = b + 1e-12 * b;
      fa = f(a);
      continue;
    }
    if ((fa < 0.0) != (fb < 0.0)) {
      std::uintmax_t iterations = 200;
      const auto bracket = boost::math::tools::toms748_solve(
          f, a, b, fa, fb, boost::math::tools::eps_tolerance<double>(options.bits), iterations);
      roots.push_back(0.5 * (bracket.first + bracket.second));
    }
    a = b;
    fa = fb;
    if (a > sLimit) {
      throw NumericalFailure("frequency equation: found only " + std::to_string(roots.size()) +
                             " of " + std::to_string(count) +
                             " roots below beta l = " + detail::formatValue(sLimit));
    }
  }
  return roots;
}
#else
    ;
#endif

}  // namespace flexlink
