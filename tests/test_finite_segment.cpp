// An independent check of the nonlinear and geometrically exact models: the paper's arm as a
// finite-segment model (each
// link a chain of rigid pieces joined by rotational springs EI / dx, Huston's finite segment
// method), which is geometrically exact and exactly inextensible, and shares no code with the
// modal model but the rigid-chain kinematics (links with 0 modes, for which the closed form has
// no truncation). Pieces: a half piece clamped to the hub, K - 1 whole pieces, a half piece at the
// tip, with the K springs at the midpoints of K equal lengths (second-order lumping).
#include <catch2/catch.hpp>
#include <tuple>
#include <utility>

#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/inputs.hpp"
#include "support.hpp"

using namespace flexlink;

namespace {

struct Sample {
  double theta1;
  Eigen::Vector2d tip;
};

std::vector<Sample> segmentRun(int K, double amplitude) {
  const ArmParameters paper = deLucaSiciliano1991Arm(0);
  ArmParameters p = paper;
  p.links.clear();
  for (int i = 0; i < 2; ++i) {
    for (int k = 0; k <= K; ++k) {
      LinkParameters piece = paper.links[static_cast<std::size_t>(i)];
      const double dx = piece.length / K;
      piece.length = (k == 0 || k == K) ? dx / 2 : dx;
      piece.modes = 0;
      if (k > 0) piece.hubMass = piece.hubInertia = 0.0;
      p.links.push_back(piece);
    }
  }
  const DynamicArm arm(p);
  const int n = arm.links();
  const double spring = paper.links[0].rigidity / (paper.links[0].length / K);
  auto input = [&](double t, const Eigen::VectorXd& q, const Eigen::VectorXd&) {
    Eigen::VectorXd u = -spring * q;
    const double hub = t < 0.5 ? amplitude : (t < 1.0 ? -amplitude : 0.0);
    u(0) = hub;
    u(K + 1) = hub;
    return u;
  };
  CvodeOptions options;
  options.outputStep = 1.0;
  options.maxSteps = 10000000;
  Trajectory<DynamicArm> out;
  simulateCvode(arm, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n), input, options, out,
                {0.5, 1.0});
  std::vector<Sample> samples;
  for (std::size_t k = 0; k < out.size(); ++k) samples.push_back({out.q[k](0), out.tip[k]});
  return samples;
}

std::vector<Sample> modalRun(int modes, ArmModel model, double amplitude = 0.2,
                             int quadratureRefinement = 1) {
  ArmParameters p = deLucaSiciliano1991Arm(modes);
  p.model = model;
  p.quadratureRefinement = quadratureRefinement;
  const DynamicArm arm(p);
  const auto torque =
      TorqueProfile<Eigen::Dynamic>::bangBang(Eigen::VectorXd::Constant(2, amplitude), 0.5, 1.0);
  CvodeOptions options;
  options.outputStep = 1.0;
  options.maxSteps = 2000000;  // (the undamped high modes at 1.0 N m: about 10^5 steps a second)
  Trajectory<DynamicArm> out;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.coordinates());
  simulateCvode(arm, zero, zero, torque, options, out, torque.discontinuities());
  std::vector<Sample> samples;
  for (std::size_t k = 0; k < out.size(); ++k) samples.push_back({out.q[k](0), out.tip[k]});
  return samples;
}

}  // namespace

TEST_CASE("nonlinear model against an independent finite-segment model of Fig. 9 (0.2 N m)",
          "[nonlinear][reference][slow]") {
  const auto reference = segmentRun(8, 0.2);
  const auto nonlinear = modalRun(6, ArmModel::Nonlinear);
  const auto paper = modalRun(2, ArmModel::FirstOrder);
  REQUIRE(reference.size() == 3);
  REQUIRE(nonlinear.size() == 3);
  REQUIRE(paper.size() == 3);
  for (std::size_t k = 1; k < 3; ++k) {
    const double tipNonlinear = (nonlinear[k].tip - reference[k].tip).norm();
    const double tipPaper = (paper[k].tip - reference[k].tip).norm();
    const double thetaNonlinear = std::abs(nonlinear[k].theta1 - reference[k].theta1);
    INFO("t = " << k << " s: tip off by " << tipNonlinear * 1e3 << " mm (nonlinear, 6 modes), "
                << tipPaper * 1e3 << " mm (first order, 2 modes); theta1 off by " << thetaNonlinear
                << " rad (nonlinear), " << std::abs(paper[k].theta1 - reference[k].theta1)
                << " rad (first order)");
    CHECK(tipNonlinear < 3.5e-3);
    CHECK(thetaNonlinear < 0.02);
    if (k == 2) CHECK(tipPaper > 3 * tipNonlinear);  // the first-order model has drifted
  }
}

TEST_CASE("at 1.0 N m the nonlinear model leaves the exact segment model (its limit)",
          "[nonlinear][reference][slow]") {
  // Fig. 9 at five times the torque: link-1 slopes of order 1. The nonlinear model's axial
  // foreshortening u = -1/2 int y'^2 is exact to second order in the slope only, and here it is
  // off by decimetres; a rotation-field (elastica) parametrisation would be needed. Measured
  // (docs/models.md): segment model K = 6 and 12 agree to 0.5 mm at t = 1 s; the modal model with
  // 8 modes is 0.12 m away. This test pins the limit so that a better model shows up here.
  const auto reference = segmentRun(6, 1.0);
  const auto nonlinear = modalRun(6, ArmModel::Nonlinear, 1.0);
  REQUIRE(reference.size() == 3);
  REQUIRE(nonlinear.size() == 3);
  const double off = (nonlinear[1].tip - reference[1].tip).norm();
  INFO("t = 1 s: tip off by " << off << " m");
  CHECK(off > 0.05);
}

namespace {
/// theta1 and tip of two runs at the samples [first, 3) (1: t = 1 s and 2 s; 2: 2 s only):
/// the largest differences.
std::pair<double, double> apart(const std::vector<Sample>& a, const std::vector<Sample>& b,
                                std::size_t first = 1, std::size_t last = 3) {
  double theta = 0.0, tip = 0.0;
  for (std::size_t k = first; k < last; ++k) {
    theta = std::max(theta, std::abs(a[k].theta1 - b[k].theta1));
    tip = std::max(tip, (a[k].tip - b[k].tip).norm());
  }
  return {theta, tip};
}
}  // namespace

TEST_CASE("geometrically exact Fig. 9 converges in the modes at 0.2 and 1.0 N m",
          "[geometrically_exact][reference][slow]") {
  // At 1.0 N m the comparison is at t = 1 s, the end of the torque: in the free motion after it
  // the 8-mode arm amplifies perturbations by about 10^7 in a second (below), so that no model
  // of it is determined to 1e-3 rad at 2 s.
  for (double amplitude : {0.2, 1.0}) {
    const std::size_t last = amplitude < 0.5 ? 3 : 2;
    std::vector<std::vector<Sample>> runs;
    for (int modes : {2, 4, 6, 8}) {
      runs.push_back(modalRun(modes, ArmModel::GeometricallyExact, amplitude));
      REQUIRE(runs.back().size() == 3);
    }
    for (std::size_t r = 1; r < runs.size(); ++r) {
      const auto [theta, tip] = apart(runs[r], runs[r - 1], 1, last);
      INFO(amplitude << " N m, " << 2 * r << " -> " << 2 * r + 2 << " modes: theta1 moves " << theta
                     << " rad, the tip " << tip * 1e3 << " mm");
      CHECK(std::isfinite(theta));
      if (r == 3) {
        CHECK(theta < 1e-3);
        CHECK(tip < 1e-3);
      }
    }
    if (amplitude > 0.5) {
      // the sensitivity: doubling the quadrature's panels changes B and h by < 1e-10
      // (test_geometrically_exact), which moves nothing at 1 s and more than the tolerance at 2 s
      const auto refined = modalRun(8, ArmModel::GeometricallyExact, amplitude, 2);
      const auto [theta1, tip1] = apart(refined, runs[3], 1, 2);
      const auto [theta2, tip2] = apart(refined, runs[3], 2, 3);
      INFO("1.0 N m, 8 modes, panels doubled: theta1 moves " << theta1 << " rad at 1 s, " << theta2
                                                             << " rad at 2 s");
      CHECK(theta1 < 1e-5);
      CHECK(tip1 < 1e-5);
      CHECK(theta2 > 1e-3);
    }
  }
}

namespace {
/// The modal model with 8 modes per link against the segment model refined from 12 to 16
/// pieces per link, which moves less than the tolerance itself, at the samples [1, last).
void checkAgainstSegments(double amplitude, double thetaTolerance, double tipTolerance,
                          std::size_t last) {
  const auto coarse = segmentRun(12, amplitude), fine = segmentRun(16, amplitude);
  const auto modal = modalRun(8, ArmModel::GeometricallyExact, amplitude);
  REQUIRE(coarse.size() == 3);
  REQUIRE(fine.size() == 3);
  REQUIRE(modal.size() == 3);
  const auto [refTheta, refTip] = apart(coarse, fine, 1, last);
  const auto [theta, tip] = apart(modal, fine, 1, last);
  INFO(amplitude << " N m: segment model 12 -> 16 pieces moves theta1 " << refTheta
                 << " rad, the tip " << refTip * 1e3 << " mm; geometrically exact (8 modes) off "
                 << "by " << theta << " rad, " << tip * 1e3 << " mm");
  CHECK(refTheta < thetaTolerance);
  CHECK(refTip < tipTolerance);
  CHECK(theta < thetaTolerance);
  CHECK(tip < tipTolerance);
}
}  // namespace

// (K = 24 pieces take 4 and 11 minutes here; measured once, docs/models.md: the modal model is
// closer to it still, 2.7e-4 rad / 0.07 mm at 0.2 N m and 3.6e-4 rad / 0.27 mm at 1.0 N m.)
TEST_CASE("geometrically exact Fig. 9 at 0.2 N m against the refined finite-segment model",
          "[geometrically_exact][reference][slow]") {
  checkAgainstSegments(0.2, 2e-3, 2e-3, 3);  // t = 1 s and 2 s
}

TEST_CASE("geometrically exact Fig. 9 at 1.0 N m against the refined finite-segment model",
          "[geometrically_exact][reference][slow]") {
  checkAgainstSegments(1.0, 5e-3, 5e-3, 2);  // t = 1 s (2 s: see the convergence test above)
}
