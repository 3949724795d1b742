// Modal analysis of a clamped link with a tip body (paper Sec. IV, eqs. 14-24, 30).
#include <Eigen/Eigenvalues>
#include <boost/math/quadrature/gauss.hpp>
#include <catch2/catch.hpp>
#include <cmath>

#include "flexlink/core/gauss_legendre.hpp"
#include "support.hpp"

using namespace flexlink;

namespace {

// Independent reference: cubic Hermite finite elements of the same beam, consistent mass,
// the tip body's mass matrix on the last node; eigenvalues omega^2 converge from above.
Eigen::VectorXd finiteElementOmegas(const BeamProperties& beam, const TipBody& tip, int elements) {
  const int dofs = 2 * elements;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(dofs, dofs), M = Eigen::MatrixXd::Zero(dofs, dofs);
  const double h = beam.length / elements;
  Eigen::Matrix4d ke, me;
  ke << 12, 6 * h, -12, 6 * h, 6 * h, 4 * h * h, -6 * h, 2 * h * h, -12, -6 * h, 12, -6 * h, 6 * h,
      2 * h * h, -6 * h, 4 * h * h;
  me << 156, 22 * h, 54, -13 * h, 22 * h, 4 * h * h, 13 * h, -3 * h * h, 54, 13 * h, 156, -22 * h,
      -13 * h, -3 * h * h, -22 * h, 4 * h * h;
  ke *= beam.rigidity / (h * h * h);
  me *= beam.density * h / 420.0;
  for (int e = 0; e < elements; ++e) {
    for (int a = 0; a < 4; ++a) {
      for (int b = 0; b < 4; ++b) {
        const int ga = 2 * e + a - 2, gb = 2 * e + b - 2;  // node 0 is clamped
        if (ga < 0 || gb < 0) continue;
        K(ga, gb) += ke(a, b);
        M(ga, gb) += me(a, b);
      }
    }
  }
  M(dofs - 2, dofs - 2) += tip.mass;
  M(dofs - 1, dofs - 1) += tip.inertia;
  M(dofs - 2, dofs - 1) += tip.firstMoment;
  M(dofs - 1, dofs - 2) += tip.firstMoment;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(K, M);
  return solver.eigenvalues().cwiseSqrt();
}

int signChanges(const DimensionlessTip& tip, double from, double to, double step) {
  int changes = 0;
  double previous = frequencyDeterminant(from, tip);
  for (double s = from + step; s <= to; s += step) {
    const double current = frequencyDeterminant(s, tip);
    if ((previous < 0.0) != (current < 0.0)) ++changes;
    previous = current;
  }
  return changes;
}

// Position of the interior node (zero crossing) of a mode shape, or the length if none.
double interiorNode(const ModeShape& shape) {
  const int samples = 4000;
  double previous = shape.value(shape.length * 1e-3);
  for (int k = 2; k <= samples; ++k) {
    const double x = shape.length * k / samples;
    const double current = shape.value(x);
    if ((previous < 0.0) != (current < 0.0)) return x;
    previous = current;
  }
  return shape.length;
}

const BeamProperties kPaperBeam{0.5, 0.2, 1.0};
const double kJo = 0.2 * 0.5 * 0.5 * 0.5 / 3.0;
TipBody paperLink1Tip(double payloadScale) {  // eq. (28), (MD)_1 = 0
  const double mp = 0.1 * payloadScale, Jp = 0.0005 * payloadScale;
  return {0.1 + 1.0 + mp, kJo + 0.1 + Jp + mp * 0.25, 0.0};
}
TipBody paperLink2Tip(double payloadScale) {  // eq. (29)
  return {0.1 * payloadScale, 0.0005 * payloadScale, 0.0};
}

}  // namespace

TEST_CASE("the 20-point Gauss-Legendre rule equals Boost.Math's table and is exact to degree 39",
          "[modes][quadrature]") {
  using Boost = boost::math::quadrature::gauss<double, 20>;
  const GaussLegendre20& rule = GaussLegendre20::rule();
  REQUIRE(Boost::abscissa().size() == rule.abscissa.size());
  for (std::size_t i = 0; i < rule.abscissa.size(); ++i) {
    CHECK(std::abs(rule.abscissa[i] - Boost::abscissa()[i]) <= 1e-16);
    CHECK(std::abs(rule.weight[i] - Boost::weights()[i]) <= 1e-16 * Boost::weights()[i] * 4);
    if (i > 0) CHECK(rule.abscissa[i] > rule.abscissa[i - 1]);  // ascending, as Boost's
  }
  // integral_{-1}^{1} x^k dx = 2 / (k + 1) for even k, 0 for odd k, exactly up to k = 39
  for (int k = 0; k <= 39; ++k) {
    double sum = 0.0;
    for (std::size_t i = 0; i < rule.abscissa.size(); ++i)
      sum += rule.weight[i] * (std::pow(rule.abscissa[i], k) + std::pow(-rule.abscissa[i], k));
    CHECK(std::abs(sum - (k % 2 == 0 ? 2.0 / (k + 1) : 0.0)) < 1e-15);
  }
  // and not beyond: x^40 is off by the rule's error term
  double sum40 = 0.0;
  for (std::size_t i = 0; i < rule.abscissa.size(); ++i)
    sum40 += 2.0 * rule.weight[i] * std::pow(rule.abscissa[i], 40);
  CHECK(std::abs(sum40 - 2.0 / 41.0) > 1e-12);
}

TEST_CASE("clamped-free roots match the classical values", "[modes]") {
  const ModeSet<Eigen::Dynamic> set(BeamProperties{1.0, 1.0, 1.0}, TipBody{}, 20);
  const double classical[] = {1.875104068711961, 4.694091132974175, 7.854757438237613,
                              10.995540734875467, 14.137168391046470};
  for (int j = 0; j < 5; ++j) CHECK(std::abs(set.beta()(j) - classical[j]) < 1e-9);
  for (int j = 9; j < 20; ++j) CHECK(std::abs(set.beta()(j) - (2 * j + 1) * M_PI / 2) < 1e-9);
  // omega = beta^2 sqrt(EI / rho)
  const ModeSet<3> stiff(BeamProperties{2.0, 0.5, 8.0}, TipBody{}, 3);
  CHECK(stiff.omega()(0) == Approx(std::pow(classical[0] / 2.0, 2) * 4.0).epsilon(1e-12));
}

TEST_CASE("the paper's Section VII modal table is reproduced", "[modes][paper]") {
  const ModeSet<2> link1(kPaperBeam, paperLink1Tip(1.0));
  const ModeSet<2> link2(kPaperBeam, paperLink2Tip(1.0));
  auto printed = [](double value, double table, double lastDigit) {
    return std::abs(value - table) <= 0.5 * lastDigit + 1e-12;
  };
  const auto f1 = link1.frequencyHz(), f2 = link2.frequencyHz();
  CHECK(printed(f1(0), 0.48, 0.01));
  CHECK(printed(f1(1), 1.80, 0.01));
  CHECK(printed(f2(0), 2.18, 0.01));
  CHECK(printed(f2(1), 15.91, 0.01));
  CHECK(printed(link1.tipValue()(0), 0.186, 1e-3));
  CHECK(printed(link1.tipValue()(1), 0.215, 1e-3));
  CHECK(printed(link1.tipSlope()(0), 0.657, 1e-3));
  CHECK(printed(link1.tipSlope()(1), -0.560, 1e-3));
  CHECK(printed(link2.tipValue()(0), 0.883, 1e-3));
  CHECK(printed(link2.tipValue()(1), -0.069, 1e-3));
  CHECK(printed(link2.tipSlope()(0), 2.641, 1e-3));
  CHECK(printed(link2.tipSlope()(1), -10.853, 1e-3));
  CHECK(printed(link1.v()(0), 0.007, 1e-3));
  CHECK(printed(link1.v()(1), 0.013, 1e-3));
  CHECK(printed(link2.v()(0), 0.033, 1e-3));
  CHECK(printed(link2.v()(1), 0.054, 1e-3));
  CHECK(printed(link1.w()(0), 0.002, 1e-3));
  CHECK(printed(link1.w()(1), 0.004, 1e-3));
  CHECK(printed(link2.w()(0), 0.012, 1e-3));
  CHECK(printed(link2.w()(1), 0.016, 1e-3));
  // Unrounded values with J_o = rho l^3 / 3 (from an independent derivation), to 1e-5.
  const double fRef[] = {0.47969, 1.79659, 2.17833, 15.91451};
  const double vRef[] = {0.006557, 0.013122, 0.033259, 0.054397};
  const double wRef[] = {0.002432, 0.004473, 0.012182, 0.015566};
  for (int j = 0; j < 2; ++j) {
    CHECK(std::abs(f1(j) - fRef[j]) < 1e-5);
    CHECK(std::abs(f2(j) - fRef[2 + j]) < 1e-5);
    CHECK(std::abs(link1.v()(j) - vRef[j]) < 1e-5);
    CHECK(std::abs(link2.v()(j) - vRef[2 + j]) < 1e-5);
    CHECK(std::abs(link1.w()(j) - wRef[j]) < 1e-5);
    CHECK(std::abs(link2.w()(j) - wRef[2 + j]) < 1e-5);
  }
  // The paper rounds J_o to 0.0083. That reproduces the table too, except phi'12e =
  // -0.560535, which rounds to -0.561 (one unit off in the last printed digit; docs/errata.md).
  TipBody rounded = paperLink1Tip(1.0);
  rounded.inertia += 0.0083 - kJo;
  const ModeSet<2> link1Rounded(kPaperBeam, rounded);
  CHECK(printed(link1Rounded.frequencyHz()(0), 0.48, 0.01));
  CHECK(printed(link1Rounded.frequencyHz()(1), 1.80, 0.01));
  CHECK(printed(link1Rounded.tipValue()(0), 0.186, 1e-3));
  CHECK(printed(link1Rounded.tipValue()(1), 0.215, 1e-3));
  CHECK(printed(link1Rounded.tipSlope()(0), 0.657, 1e-3));
  CHECK(std::abs(link1Rounded.tipSlope()(1) - (-0.560)) < 1e-3);
}

TEST_CASE("the node of phi_22 moves toward the tip as the payload grows", "[modes][paper]") {
  const double none = interiorNode(ModeSet<2>(kPaperBeam, paperLink2Tip(0.0)).shape(1));
  const double nominal = interiorNode(ModeSet<2>(kPaperBeam, paperLink2Tip(1.0)).shape(1));
  const double twice = interiorNode(ModeSet<2>(kPaperBeam, paperLink2Tip(2.0)).shape(1));
  INFO("node of phi22 at x/l = " << none / 0.5 << ", " << nominal / 0.5 << ", " << twice / 0.5);
  CHECK(none < nominal);
  CHECK(nominal < twice);
  CHECK(none / 0.5 == Approx(0.7834).margin(2e-3));  // clamped-free second mode node
  // Link 1's shapes barely change with the payload (Figs. 2a-4a); link 2's do (2b-4b).
  auto shapeChange = [](const TipBody& light, const TipBody& heavy, int mode) {
    const ModeSet<2> a(kPaperBeam, light), b(kPaperBeam, heavy);
    const double ta = a.shape(mode).value(0.5), tb = b.shape(mode).value(0.5);
    double change = 0.0;
    for (int k = 1; k <= 50; ++k) {
      const double x = 0.5 * k / 50;
      change =
          std::max(change, std::abs(a.shape(mode).value(x) / ta - b.shape(mode).value(x) / tb));
    }
    return change;
  };
  const double link1Change = shapeChange(paperLink1Tip(0.0), paperLink1Tip(2.0), 1);
  const double link2Change = shapeChange(paperLink2Tip(0.0), paperLink2Tip(2.0), 1);
  INFO("largest change of phi_2(x)/phi_2(l): link 1 " << link1Change << ", link 2 " << link2Change);
  CHECK(link1Change < 0.1);
  CHECK(link2Change > 10 * link1Change);
}

TEST_CASE("20 modes are orthogonal in the boundary-weighted product and K is diagonal", "[modes]") {
  const BeamProperties beam{0.8, 0.3, 2.5};
  const double m = beam.mass(), l = beam.length;
  const TipBody tips[] = {
      {0.0, 0.0, 0.0}, {1e3 * m, 1e3 * m * l * l, 0.0}, {5.0 * m, 2.0 * m * l * l, 1.5 * m * l}};
  double worst = 0.0;
  for (const TipBody& tip : tips) {
    const DynamicModeSet set(beam, tip, 20);
    const Eigen::MatrixXd g = set.orthogonality() / m;
    const double orthogonality = (g - Eigen::MatrixXd::Identity(20, 20)).cwiseAbs().maxCoeff();
    worst = std::max(worst, orthogonality);
    CHECK(orthogonality < 1e-10);
    const Eigen::VectorXd omega = set.omega();
    for (int j = 0; j < 20; ++j) {
      for (int k = 0; k < 20; ++k) {
        const double expected = (j == k) ? omega(j) * omega(j) * m : 0.0;
        CHECK(std::abs(set.stiffness()(j, k) - expected) < 1e-10 * omega(j) * omega(k) * m);
      }
    }
    for (int j = 1; j < 20; ++j) CHECK(set.beta()(j) > set.beta()(j - 1));
    for (int j = 0; j < 20; ++j) CHECK(set.shape(j).derivative(2, 0.0) > 0.0);
  }
  WARN("largest orthogonality error at 20 modes: " << worst);
}

TEST_CASE("no root is skipped or repeated: grid sign changes and finite elements agree",
          "[modes]") {
  const double mus[] = {0.0, 0.3, 10.0, 1e3};
  const double js[] = {0.0, 0.05, 1.0, 1e3};
  for (double mu : mus) {
    for (double j : js) {
      const DimensionlessTip tip{mu, j, 0.0};
      const std::vector<double> roots = frequencyRoots(20, tip);
      const double bound = 0.5 * (roots[18] + roots[19]);
      const int grid = signChanges(tip, 1e-4, bound, 1e-3);
      INFO("mu = " << mu << ", j = " << j);
      CHECK(grid == 19);
      for (std::size_t k = 1; k < roots.size(); ++k) CHECK(roots[k] - roots[k - 1] > 1e-3);
    }
  }
  // Finite elements of the same beam: the first modes agree to 1e-6 relative.
  const BeamProperties beam{1.0, 1.0, 1.0};
  const TipBody bodies[] = {{0.0, 0.0, 0.0}, {10.0, 1.0, 0.0}, {1e3, 1e3, 0.0}, {4.0, 1.0, 1.5}};
  for (const TipBody& tip : bodies) {
    const DynamicModeSet set(beam, tip, 8);
    const Eigen::VectorXd fe = finiteElementOmegas(beam, tip, 160);
    for (int k = 0; k < 8; ++k) {
      INFO("tip " << tip.mass << " " << tip.inertia << " " << tip.firstMoment << " mode " << k);
      CHECK(std::abs(fe(k) - set.omega()(k)) < 1e-6 * set.omega()(k));
    }
  }
}

TEST_CASE("for MD = 0 the determinant has the roots of the paper's eq. (22)", "[modes]") {
  const DimensionlessTip tips[] = {
      {1.2 / 0.1, 0.1338 / 0.0125, 0.0}, {0.0, 0.0, 0.0}, {2.0, 0.0, 0.0}, {0.0, 3.0, 0.0}};
  for (const auto& tip : tips) {
    const std::vector<double> roots = frequencyRoots(6, tip);
    for (double s : roots) {
      const double scale = (1.0 + tip.mu * s) * (1.0 + tip.j * s * s * s);
      CHECK(std::abs(paperFrequencyEquation22(s, tip.mu, tip.j)) < 1e-12 * scale);
    }
    // and no other roots in between: eq. (22) changes sign exactly as often
    int changes = 0;
    double previous = paperFrequencyEquation22(1e-4, tip.mu, tip.j);
    for (double s = 1e-4 + 1e-3; s < 0.5 * (roots[4] + roots[5]); s += 1e-3) {
      const double current = paperFrequencyEquation22(s, tip.mu, tip.j);
      if ((previous < 0.0) != (current < 0.0)) ++changes;
      previous = current;
    }
    CHECK(changes == 5);
  }
}

TEST_CASE("high modes satisfy the boundary conditions without cancellation", "[modes]") {
  const BeamProperties beam{1.0, 1.0, 1.0};
  const TipBody tip{0.5, 0.02, 0.05};
  const DynamicModeSet set(beam, tip, 25);  // beta l of mode 25 is about 74
  REQUIRE(set.beta()(24) * beam.length > 70.0);
  for (int j = 0; j < 25; ++j) {
    const ModeShape& shape = set.shape(j);
    const auto base = shape.all(0.0);
    const auto end = shape.all(beam.length);
    const double w2 = set.omega()(j) * set.omega()(j);
    const double scale = std::pow(set.beta()(j), 3);  // size of phi''' for a unit shape
    CHECK(std::abs(base[0]) < 1e-12);
    CHECK(std::abs(base[1]) < 1e-12 * set.beta()(j));
    CHECK(std::abs(beam.rigidity * end[2] -
                   w2 * (tip.inertia * end[1] + tip.firstMoment * end[0])) < 1e-9 * scale);
    CHECK(std::abs(beam.rigidity * end[3] + w2 * (tip.mass * end[0] + tip.firstMoment * end[1])) <
          1e-9 * scale);
  }
}

TEST_CASE("bad modal parameters are rejected with a message naming them", "[modes][errors]") {
  CHECK_THROWS_WITH(DynamicModeSet(BeamProperties{-0.5, 0.2, 1.0}, TipBody{}, 2),
                    Catch::Contains("link.length") && Catch::Contains("-0.5"));
  CHECK_THROWS_WITH(DynamicModeSet(BeamProperties{0.5, 0.0, 1.0}, TipBody{}, 2),
                    Catch::Contains("link.density") && Catch::Contains("0"));
  CHECK_THROWS_WITH(DynamicModeSet(BeamProperties{0.5, 0.2, NAN}, TipBody{}, 2),
                    Catch::Contains("link.rigidity") && Catch::Contains("nan"));
  CHECK_THROWS_WITH(DynamicModeSet(kPaperBeam, TipBody{-1.0, 0.0, 0.0}, 2),
                    Catch::Contains("tip.mass") && Catch::Contains("-1"));
  CHECK_THROWS_WITH(DynamicModeSet(kPaperBeam, TipBody{1.0, -2.0, 0.0}, 2),
                    Catch::Contains("tip.inertia") && Catch::Contains("-2"));
  CHECK_THROWS_WITH(DynamicModeSet(kPaperBeam, TipBody{1.0, 1.0, 3.0}, 2),
                    Catch::Contains("tip.first_moment") && Catch::Contains("3"));
  CHECK_THROWS_WITH(DynamicModeSet(kPaperBeam, TipBody{}, 0), Catch::Contains("mode count"));
  CHECK_THROWS_AS(ModeSet<3>(kPaperBeam, TipBody{}, 2), InvalidParameter);
  CHECK_THROWS_AS(DynamicModeSet(kPaperBeam, TipBody{INFINITY, 0.0, 0.0}, 2), Error);
}
