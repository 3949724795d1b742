/// \file
/// A planar vector as a complex number x + i y over any scalar type: double for the dynamics,
/// an automatic-differentiation scalar for their derivatives (std::complex is specified for
/// float, double and long double only).
#pragma once

#include <cmath>

#include "flexlink/core/inline.hpp"

namespace flexlink {

/// Default construction leaves x and y as S's default construction does (uninitialised for
/// double, like a double), so arrays of scratch cost nothing to create; write
/// `Planar<S>(S(0), S(0))` or `Planar<S>{}` for zeros.
template <class S>
struct Planar {
  S x, y;

  Planar() = default;
  Planar(const S& re, const S& im) : x(re), y(im) {}

  /// e^{i angle}
  template <class A>
  static Planar polar(const A& angle) {
    using std::cos;
    using std::sin;
    return Planar(S(cos(angle)), S(sin(angle)));
  }
  const S& real() const noexcept { return x; }
  const S& imag() const noexcept { return y; }
  FLEXLINK_INLINE Planar conj() const { return Planar(x, S(-y)); }
  /// i z (a quarter turn)
  FLEXLINK_INLINE Planar turned() const { return Planar(S(-y), x); }

  FLEXLINK_INLINE Planar& operator+=(const Planar& o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  friend FLEXLINK_INLINE Planar operator+(Planar a, const Planar& b) { return a += b; }
  friend FLEXLINK_INLINE Planar operator-(const Planar& a, const Planar& b) {
    return Planar(S(a.x - b.x), S(a.y - b.y));
  }
  friend FLEXLINK_INLINE Planar operator-(const Planar& a) { return Planar(S(-a.x), S(-a.y)); }
  friend FLEXLINK_INLINE Planar operator*(const Planar& a, const Planar& b) {
    return Planar(S(a.x * b.x - a.y * b.y), S(a.x * b.y + a.y * b.x));
  }
  template <class T>
  friend FLEXLINK_INLINE Planar operator*(const T& s, const Planar& a) {
    return Planar(S(s * a.x), S(s * a.y));
  }
};

/// Re(conj(a) b), the dot product of a and b as plane vectors.
template <class S>
FLEXLINK_INLINE S dot(const Planar<S>& a, const Planar<S>& b) {
  return S(a.x * b.x + a.y * b.y);
}

}  // namespace flexlink
