/// \file
/// sin x and cos x together, inline and with a short dependency chain: the first step of every
/// generated kernel (arm/generated/kernels.hpp), on the serial path of an RK4 step, where
/// glibc's sincos is an out-of-line call whose latency heads the chain (docs/performance.md,
/// the paper run).
///
/// |x| <= pi/2: Taylor polynomials in z = x^2 to degree 21 (sin) and 22 (cos), whose truncation
/// error is below 2e-18 there, with the coefficients 1/n! as written; cos as (1 - z/2) plus a
/// correction so that its leading terms round once. Up to |x| = 1e5: reduction by multiples of
/// pi/2 in two fused steps (pi/2 as a sum of two doubles), then the same polynomials on the
/// remainder and the quadrant's signs (where FMA instructions exist). Beyond, and for NaN and
/// infinities: std::sin, std::cos.
/// Absolute error at most 3.4e-16 against std::sin / std::cos (tests/test_sincos.cpp).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

namespace flexlink::detail {

/// sin r and cos r for |r| <= pi/2.
inline void sinCosNear(double r, double& s, double& c) noexcept {
  const double z = r * r, z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  // (-1)^k / (2k + 3)! and (-1)^k / (2k + 4)!, k = 0..9
  constexpr double S0 = -1.0 / 6.0, S1 = 1.0 / 120.0, S2 = -1.0 / 5040.0, S3 = 1.0 / 362880.0,
                   S4 = -1.0 / 39916800.0, S5 = 1.0 / 6227020800.0, S6 = -1.0 / 1307674368000.0,
                   S7 = 1.0 / 355687428096000.0, S8 = -1.0 / 121645100408832000.0,
                   S9 = 1.0 / 51090942171709440000.0;
  constexpr double C0 = 1.0 / 24.0, C1 = -1.0 / 720.0, C2 = 1.0 / 40320.0, C3 = -1.0 / 3628800.0,
                   C4 = 1.0 / 479001600.0, C5 = -1.0 / 87178291200.0, C6 = 1.0 / 20922789888000.0,
                   C7 = -1.0 / 6402373705728000.0, C8 = 1.0 / 2432902008176640000.0,
                   C9 = -1.0 / 1124000727777607680000.0;
  // (Estrin's scheme: the chain grows with the log of the degree)
  const double ps = ((S0 + S1 * z) + z2 * (S2 + S3 * z)) +
                    z4 * ((S4 + S5 * z) + z2 * (S6 + S7 * z)) + z8 * (S8 + S9 * z);
  const double pc = ((C0 + C1 * z) + z2 * (C2 + C3 * z)) +
                    z4 * ((C4 + C5 * z) + z2 * (C6 + C7 * z)) + z8 * (C8 + C9 * z);
  s = std::copysign(r + (r * z) * ps, r);  // (sin r has the sign of r here: also sin -0 = -0)
  const double half = 0.5 * z, w = 1.0 - half;
  c = w + (((1.0 - w) - half) + z2 * pc);  // (1 - w - half: the rounding error of w)
}

/// s = sin x, c = cos x.
inline void sinCos(double x, double& s, double& c) noexcept {
  constexpr double halfPi = 1.5707963267948966;         // pi/2 rounded
  constexpr double halfPiTail = 6.123233995736766e-17;  // pi/2 - halfPi
  constexpr double twoOverPi = 0.63661977236758134308;
  constexpr double shifter = 6755399441055744.0;  // 1.5 * 2^52: rounds to an integer
  const double magnitude = std::abs(x);
  if (magnitude <= halfPi) {
    sinCosNear(x, s, c);
    return;
  }
#if defined(__FMA__) || defined(__FP_FAST_FMA)
  constexpr double reduced = 1.0e5;  // (the reduction below needs fused multiply-adds)
#else
  constexpr double reduced = 0.0;  // (without FMA instructions std::fma is a slow call)
#endif
  if (!(magnitude <= reduced)) {  // (also NaN)
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  const double shifted = x * twoOverPi + shifter;
  const double k = shifted - shifter;  // the nearest integer to x / (pi/2)
  std::int64_t bits;
  std::memcpy(&bits, &shifted, sizeof bits);
  const int quadrant = static_cast<int>(bits & 3);  // k mod 4
  const double r = std::fma(-k, halfPiTail, std::fma(-k, halfPi, x));
  double sr, cr;
  sinCosNear(r, sr, cr);
  const double a = (quadrant & 1) ? cr : sr, b = (quadrant & 1) ? sr : cr;
  s = (quadrant & 2) ? -a : a;
  c = ((quadrant + 1) & 2) ? -b : b;
}

}  // namespace flexlink::detail
