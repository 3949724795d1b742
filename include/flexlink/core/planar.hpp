/// \file
/// A planar vector as a complex number x + i y over any scalar type: double for the dynamics,
/// an automatic-differentiation scalar for their derivatives (std::complex is specified for
/// float, double and long double only).
#pragma once

#include <cmath>

namespace flexlink {

template <class S>
struct Planar {
  S x{}, y{};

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
  Planar conj() const { return Planar(x, S(-y)); }
  /// i z (a quarter turn)
  Planar turned() const { return Planar(S(-y), x); }

  Planar& operator+=(const Planar& o) {
    x += o.x;
    y += o.y;
    return *this;
  }
  friend Planar operator+(Planar a, const Planar& b) { return a += b; }
  friend Planar operator-(const Planar& a, const Planar& b) {
    return Planar(S(a.x - b.x), S(a.y - b.y));
  }
  friend Planar operator-(const Planar& a) { return Planar(S(-a.x), S(-a.y)); }
  friend Planar operator*(const Planar& a, const Planar& b) {
    return Planar(S(a.x * b.x - a.y * b.y), S(a.x * b.y + a.y * b.x));
  }
  template <class T>
  friend Planar operator*(const T& s, const Planar& a) {
    return Planar(S(s * a.x), S(s * a.y));
  }
};

/// Re(conj(a) b), the dot product of a and b as plane vectors.
template <class S>
S dot(const Planar<S>& a, const Planar<S>& b) {
  return S(a.x * b.x + a.y * b.y);
}

}  // namespace flexlink
