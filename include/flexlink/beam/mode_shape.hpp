/// \file
/// Clamped mode shapes in a cancellation-free basis.
///
/// Eq. (19) with the clamped conditions (20), phi = C1 (sin - sinh) + C2 (cos - cosh), loses
/// all digits for beta l >~ 20 because sinh and cosh cancel. We use the equivalent basis
///   u(xi) = sin(s xi) - cos(s xi) + exp(-s xi),
///   w(xi) = exp(s (xi - 1)) + exp(-s) (exp(-s xi) - 2 cos(s xi)),
/// with s = beta l and xi = x / l. Both satisfy phi(0) = phi'(0) = 0 and are O(1) on
/// [0, 1] for every s, so phi = A u + R w is evaluated without cancellation.
#pragma once

#include <array>
#include <cmath>

namespace flexlink {

/// Values of u and w and their first three derivatives with respect to s xi, at xi.
/// Index k holds d^k/d(s xi)^k, so d^k phi/dx^k = (s/l)^k (A u[k] + R w[k]).
struct ClampedBasis {
  std::array<double, 4> u{};
  std::array<double, 4> w{};

  static ClampedBasis at(double s, double xi) noexcept {
    const double sn = std::sin(s * xi);
    const double cs = std::cos(s * xi);
    const double decay = std::exp(-s * xi);
    const double grow = std::exp(s * (xi - 1.0));
    const double tail = std::exp(-s);
    ClampedBasis b;
    b.u = {sn - cs + decay, cs + sn - decay, -sn + cs + decay, -cs - sn - decay};
    b.w = {grow + tail * (decay - 2.0 * cs), grow + tail * (-decay + 2.0 * sn),
           grow + tail * (decay + 2.0 * cs), grow + tail * (-decay - 2.0 * sn)};
    return b;
  }
};

/// One mode shape phi(x) = A u(x/l) + R w(x/l) of a clamped link of length l.
struct ModeShape {
  double s = 0.0;       ///< beta l
  double length = 1.0;  ///< l [m]
  double a = 0.0;       ///< coefficient of u
  double r = 0.0;       ///< coefficient of w

  /// d^k phi / dx^k at abscissa x in [0, l], k = 0..3.
  double derivative(int k, double x) const noexcept {
    const ClampedBasis b = ClampedBasis::at(s, x / length);
    return std::pow(s / length, k) * (a * b.u[k] + r * b.w[k]);
  }
  double value(double x) const noexcept { return derivative(0, x); }

  /// phi, phi', phi'', phi''' at x.
  std::array<double, 4> all(double x) const noexcept {
    const ClampedBasis b = ClampedBasis::at(s, x / length);
    const double beta = s / length;
    std::array<double, 4> out{};
    double scale = 1.0;
    for (int k = 0; k < 4; ++k) {
      out[k] = scale * (a * b.u[k] + r * b.w[k]);
      scale *= beta;
    }
    return out;
  }
};

}  // namespace flexlink
