// detail::sinCos (core/sincos.hpp) against std::sin and std::cos: absolute error over every
// range it treats differently, relative error near zero, the special values. Built twice where
// the machine has FMA instructions: as the other tests are, and with -mfma (the reduction path).
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "flexlink/core/sincos.hpp"

using flexlink::detail::sinCos;

namespace {

struct Errors {
  double sine = 0.0, cosine = 0.0, pythagoras = 0.0;
};

Errors maxErrors(double low, double high, int samples, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> x(low, high);
  Errors e;
  for (int i = 0; i < samples; ++i) {
    const double v = (i % 2 ? 1.0 : -1.0) * x(rng);
    double s = 0.0, c = 0.0;
    sinCos(v, s, c);
    e.sine = std::max(e.sine, std::abs(s - std::sin(v)));
    e.cosine = std::max(e.cosine, std::abs(c - std::cos(v)));
    e.pythagoras = std::max(e.pythagoras, std::abs(s * s + c * c - 1.0));
  }
  return e;
}

}  // namespace

TEST_CASE("sinCos equals std::sin and std::cos to a few ulp", "[sincos]") {
  // (the limits: 1.5 ulp of 1, where the error is largest, near |x| = pi/2)
  constexpr double tolerance = 3.4e-16;
  struct Range {
    double low, high;
  };
  const Range ranges[] = {{0.0, 0.1},      {0.1, 1.0},     {1.0, 1.5707963267948966},
                          {1.5, 1.7},      {1.7, 10.0},    {10.0, 1000.0},
                          {1000.0, 1.0e5}, {9.9e4, 1.0e5}, {1.0e5, 1.0e9}};
  unsigned seed = 1;
  for (const Range& r : ranges) {
    const Errors e = maxErrors(r.low, r.high, 200000, seed++);
    INFO("|x| in [" << r.low << ", " << r.high << "]: errors " << e.sine << ", " << e.cosine << ", "
                    << e.pythagoras);
    CHECK(e.sine <= tolerance);
    CHECK(e.cosine <= tolerance);
    CHECK(e.pythagoras <= 1.0e-15);
  }
  // multiples of pi/2 and the points next to them, where the reduction cancels most
  for (int k = -64; k <= 64; ++k) {
    const double centre = k * 1.5707963267948966;
    for (const double v : {centre, std::nextafter(centre, 1e300), std::nextafter(centre, -1e300)}) {
      double s = 0.0, c = 0.0;
      sinCos(v, s, c);
      INFO("x = " << v);
      CHECK(std::abs(s - std::sin(v)) <= tolerance);
      CHECK(std::abs(c - std::cos(v)) <= tolerance);
    }
  }
}

TEST_CASE("sinCos near zero is accurate relative to sin x", "[sincos]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> exponent(-300.0, -3.0);
  double worst = 0.0, worstCosine = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double v = std::pow(10.0, exponent(rng)) * (i % 2 ? 1.0 : -1.0);
    double s = 0.0, c = 0.0;
    sinCos(v, s, c);
    worst = std::max(worst, std::abs(s - std::sin(v)) / std::abs(std::sin(v)));
    worstCosine = std::max(worstCosine, std::abs(c - std::cos(v)));
  }
  CHECK(worst <= 2.3e-16);
  CHECK(worstCosine <= 1.2e-16);
}

TEST_CASE("sinCos of special values", "[sincos]") {
  double s = 1.0, c = 0.0;
  sinCos(0.0, s, c);
  CHECK(s == 0.0);
  CHECK_FALSE(std::signbit(s));
  CHECK(c == 1.0);
  sinCos(-0.0, s, c);
  CHECK(s == 0.0);
  CHECK(std::signbit(s));  // (sin -0 = -0)
  CHECK(c == 1.0);
  for (const double v :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    sinCos(v, s, c);
    CHECK(std::isnan(s));
    CHECK(std::isnan(c));
  }
  const double tiny = std::numeric_limits<double>::denorm_min();
  sinCos(tiny, s, c);
  CHECK(s == tiny);
  CHECK(c == 1.0);
}
