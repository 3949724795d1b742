// The nonlinear model (docs/models.md) against independent computations: B by brute-force
// quadrature of J^T rho J over the link points, h against the Christoffel symbols of B by finite
// differences, the first-order model in the small-deflection limit, positive definiteness far
// outside it, energy conservation, the classical Southwell coefficient of a rotating cantilever,
// and convergence of the paper's Fig. 9 manoeuvre in the number of modes.
#include <Eigen/Eigenvalues>
#include <boost/math/quadrature/gauss.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/paper_runs.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "reference_models.hpp"
#include "support.hpp"

using namespace flexlink;
using test::bruteForceInertia;
using test::christoffelBias;
using test::fittedSlope;
using test::relativeError;

namespace {

ArmParameters nonlinear(ArmParameters p) {
  p.model = ArmModel::Nonlinear;
  return p;
}

/// A random state whose link-tip deflections are up to `fraction` of each link's length.
Eigen::VectorXd randomState(std::mt19937& rng, const DynamicArm& arm, double fraction) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(-1.0, 1.0);
  Eigen::VectorXd q(arm.coordinates());
  for (int i = 0; i < arm.links(); ++i) {
    q(i) = angle(rng);
    const int m = arm.modes(i), o = arm.offset(i);
    double tip = 0.0;
    for (int j = 0; j < m; ++j) {
      q(o + j) = unit(rng) / (j + 1);
      tip += std::abs(arm.tipValues()(o + j) * q(o + j));
    }
    if (m > 0) q.segment(o, m) *= fraction * std::abs(unit(rng)) * arm.link(i).length / tip;
  }
  return q;
}

}  // namespace

TEST_CASE("nonlinear B equals brute-force quadrature of J^T rho J", "[nonlinear]") {
  std::mt19937 rng(11);
  for (const std::vector<int>& modes : {std::vector<int>{2}, {1, 3}, {2, 2}, {3, 0, 2}, {4, 4}}) {
    const DynamicArm arm(nonlinear(test::randomArm(rng, modes)));
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = randomState(rng, arm, 0.5);
      INFO("modes " << modes.size() << " trial " << trial);
      CHECK(relativeError(inertia(arm, q), bruteForceInertia(arm, q)) < 1e-11);
    }
  }
}

TEST_CASE("nonlinear point Jacobians are the derivatives of the positions", "[nonlinear]") {
  std::mt19937 rng(12);
  const DynamicArm arm(nonlinear(test::randomArm(rng, {3, 2, 2})));
  const Eigen::VectorXd q = randomState(rng, arm, 0.6);
  for (int link = 0; link < arm.links(); ++link) {
    const double x = 0.7 * arm.link(link).length;
    Eigen::MatrixXd J(2, arm.coordinates());
    pointJacobian(arm, link, x, q, J);
    CHECK(relativeError(J, test::pointJacobianByDifferences(arm, link, x, q)) < 1e-8);
  }
  // the tip is the end of the last link's points
  CHECK(relativeError(tipPosition(arm, q),
                      pointPosition(arm, arm.links() - 1, arm.link(arm.links() - 1).length, q)) <
        1e-14);
}

TEST_CASE("nonlinear h is the Christoffel form of its B; C qd = h, Bdot - 2C skew", "[nonlinear]") {
  std::mt19937 rng(13);
  for (const std::vector<int>& modes : {std::vector<int>{3}, {2, 2}, {1, 2, 3}}) {
    const DynamicArm arm(nonlinear(test::randomArm(rng, modes)));
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd q = randomState(rng, arm, 0.5);
      const Eigen::VectorXd qd =
          test::randomCoordinates<Eigen::VectorXd>(rng, arm.links(), arm.coordinates(), 2.0);
      const Eigen::VectorXd h = bias(arm, q, qd);
      CHECK(relativeError(h, christoffelBias(arm, q, qd)) < 1e-7);
      const Eigen::MatrixXd C = coriolisMatrix(arm, q, qd);
      CHECK(relativeError(Eigen::VectorXd(C * qd), h) < 1e-12);
      Eigen::MatrixXd Bdot = Eigen::MatrixXd::Zero(arm.coordinates(), arm.coordinates());
      for (int k = 0; k < arm.coordinates(); ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp(k) += 1e-5;
        qm(k) -= 1e-5;
        Bdot += (inertia(arm, qp) - inertia(arm, qm)) / 2e-5 * qd(k);
      }
      const Eigen::MatrixXd S = Bdot - 2 * C;
      CHECK((S + S.transpose()).cwiseAbs().maxCoeff() < 1e-7 * Bdot.cwiseAbs().maxCoeff());
      CHECK(relativeError(inertiaRate(arm, q, qd), Bdot) < 1e-7);
    }
  }
}

TEST_CASE("nonlinear model meets the first-order model in the small-deflection limit",
          "[nonlinear]") {
  // The first-order model drops every product of two deformation quantities in T (paper
  // Sec. II). What the nonlinear model adds is then, with the deflections and their rates
  // scaled by s:
  //   - O(s^2) in B over the joints (exact rotation, y^2 terms) and in the joint rows of h;
  //   - O(s) in the rows and columns of B of the deflections: the axial foreshortening moves a
  //     link's points, and the next hub, along the link, so dp/d delta gains -G delta, which
  //     couples with every other velocity to first order; and O(s) in the deflection rows of h
  //     (the same terms, and the centrifugal stiffening).
  std::mt19937 rng(14);
  for (const std::vector<int>& modes : {std::vector<int>{2, 2}, {3, 1}, {1, 2, 2}}) {
    const ArmParameters p = test::randomArm(rng, modes);
    const DynamicArm first(p), second(nonlinear(p));
    const int n = first.links(), N = first.coordinates(), M = N - n;
    const Eigen::VectorXd q0 = randomState(rng, first, 0.3);
    const Eigen::VectorXd qd0 = test::randomCoordinates<Eigen::VectorXd>(rng, n, N, 1.0);
    std::vector<double> scales, dBJoint, dBDeflection, dhJoint, dhDeflection;
    for (double s = 1e-2; s > 1e-4; s /= 2) {  // (asymptotic: first-order terms dominate)
      Eigen::VectorXd q = q0, qd = qd0;
      q.tail(M) *= s;
      qd.tail(M) *= s;
      const Eigen::VectorXd dh = bias(second, q, qd) - bias(first, q, qd);
      const Eigen::MatrixXd dB = inertia(second, q) - inertia(first, q);
      scales.push_back(s);
      dBJoint.push_back(dB.topLeftCorner(n, n).cwiseAbs().maxCoeff());
      dBDeflection.push_back(dB.rightCols(M).cwiseAbs().maxCoeff());
      dhJoint.push_back(dh.head(n).cwiseAbs().maxCoeff());
      dhDeflection.push_back(dh.tail(M).cwiseAbs().maxCoeff());
    }
    INFO("links " << modes.size());
    CHECK(std::abs(fittedSlope(scales, dBJoint) - 2.0) < 0.1);
    CHECK(std::abs(fittedSlope(scales, dBDeflection) - 1.0) < 0.1);
    CHECK(std::abs(fittedSlope(scales, dhJoint) - 2.0) < 0.1);
    CHECK(std::abs(fittedSlope(scales, dhDeflection) - 1.0) < 0.1);
    // and at zero deflection the models agree to rounding
    Eigen::VectorXd q = q0;
    q.tail(M).setZero();
    CHECK(relativeError(inertia(second, q), inertia(first, q)) < 1e-13);
    CHECK(relativeError(tipPosition(second, q), tipPosition(first, q)) < 1e-14);
  }
}

TEST_CASE("nonlinear B is positive definite with deflections up to the link length",
          "[nonlinear]") {
  std::mt19937 rng(15);
  int states = 0;
  double worst = 1.0;
  for (int links = 1; links <= 3; ++links) {
    for (int m = 1; m <= 6; ++m) {
      const DynamicArm arm(nonlinear(test::randomArm(rng, std::vector<int>(links, m))));
      for (int k = 0; k < 10000 / 18 + 1; ++k, ++states) {
        const Eigen::VectorXd q = randomState(rng, arm, 1.0);
        const Eigen::MatrixXd B = inertia(arm, q);
        REQUIRE(relativeError(B, Eigen::MatrixXd(B.transpose())) < 1e-15);
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(B, Eigen::EigenvaluesOnly);
        worst = std::min(worst, eig.eigenvalues().minCoeff() / eig.eigenvalues().maxCoeff());
      }
    }
  }
  INFO("smallest lambda_min / lambda_max over " << states << " states: " << worst);
  CHECK(states >= 10000);
  CHECK(worst > 0.0);
}

TEST_CASE("nonlinear tip: inextensible links to second order in the slope", "[nonlinear]") {
  // w(l) = l + u + i y with u = -1/2 int y'^2 and y^2 <= l int y'^2 = -2 l u (Cauchy-Schwarz),
  // so |w(l)|^2 <= l^2 + u^2: each link reaches at most u^2 / (2 l) beyond its length.
  std::mt19937 rng(16);
  const DynamicArm arm(nonlinear(test::randomArm(rng, {3, 3})));
  for (int k = 0; k < 200; ++k) {
    const Eigen::VectorXd q = randomState(rng, arm, 0.3);
    double reach = 0.0;
    for (int i = 0; i < arm.links(); ++i) {
      const double l = arm.link(i).length;
      const std::complex<double> w = detail::linkPoint(arm, i, l, q);
      const double u = w.real() - l;
      CHECK(std::norm(w) <= (l * l + u * u) * (1 + 1e-12));
      reach += std::sqrt(l * l + u * u);
    }
    CHECK(tipPosition(arm, q).norm() <= reach * (1 + 1e-12));
  }
  // the points of a bent link: |dp/dx|^2 = (1 - y'^2/2)^2 + y'^2 = 1 + y'^4/4, so the arc length
  // is l to second order in the slope, and exactly int sqrt(1 + y'^4/4)
  const DynamicArm one(nonlinear(test::randomArm(rng, {4})));
  const Eigen::VectorXd q = randomState(rng, one, 0.3);
  double arc = 0.0, predicted = 0.0;
  const int pieces = 4000;
  const double l = one.link(0).length, dx = l / pieces;
  for (int p = 0; p < pieces; ++p) {
    arc += (pointPosition(one, 0, (p + 1) * dx, q) - pointPosition(one, 0, p * dx, q)).norm();
    const double x = (p + 0.5) * dx;
    const double slope =
        (linkDeflection(one, 0, x + 1e-6, q) - linkDeflection(one, 0, x - 1e-6, q)) / 2e-6;
    predicted += std::sqrt(1 + std::pow(slope, 4) / 4) * dx;
  }
  INFO("arc length " << arc << " (predicted " << predicted << ") of a link " << l << " m long");
  CHECK(arc > l);
  CHECK(std::abs(arc - predicted) < 1e-6 * l);
}

TEST_CASE("nonlinear gravity is the gradient of its potential", "[nonlinear]") {
  std::mt19937 rng(17);
  ArmParameters p = nonlinear(test::randomArm(rng, {2, 3}));
  p.gravity = {1.5, -9.81};
  const DynamicArm arm(p);
  const Eigen::VectorXd q = randomState(rng, arm, 0.5);
  const int N = arm.coordinates();
  Eigen::VectorXd fd(N);
  Eigen::MatrixXd H(N, N);
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += 1e-6;
    qm(k) -= 1e-6;
    fd(k) = (gravitationalEnergy(arm, qp) - gravitationalEnergy(arm, qm)) / 2e-6;
    H.col(k) = (generalizedGravity(arm, qp) - generalizedGravity(arm, qm)) / 2e-6;
  }
  CHECK(relativeError(generalizedGravity(arm, q), fd) < 1e-8);
  CHECK(relativeError(gravityStiffness(arm, q), H) < 1e-7);
  // forward dynamics includes it: at rest, B qdd = -(K q + g)
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(N);
  const Eigen::VectorXd qdd = forwardDynamics(arm, q, rest, Eigen::VectorXd::Zero(2));
  const Eigen::VectorXd expected = -(arm.stiffness().cwiseProduct(q) + generalizedGravity(arm, q));
  CHECK(relativeError(Eigen::VectorXd(inertia(arm, q) * qdd), expected) < 1e-12);
  CHECK(inverseDynamics(arm, q, rest, qdd).cwiseAbs().maxCoeff() < 1e-10 * expected.norm());
}

TEST_CASE("nonlinear free motion conserves energy (CVODE, rtol 1e-10)", "[nonlinear]") {
  for (bool vertical : {false, true}) {
    ArmParameters p = nonlinear(deLucaSiciliano1991Arm(3));
    if (vertical) p.gravity = {0.0, -9.81};
    const DynamicArm arm(p);
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(arm.coordinates()), qd0 = q0;
    q0(1) = 0.8;
    q0(2) = 0.15;  // delta1_1: far outside the first-order model's range
    q0(5) = 0.1;
    qd0(0) = 2.0;
    qd0(1) = -3.0;
    CvodeOptions options;
    options.relativeTolerance = 1e-10;
    options.absoluteTolerance = 1e-12;
    options.duration = 1.0;
    options.outputStep = 0.01;
    Trajectory<DynamicArm> out;
    simulateCvode(
        arm, q0, qd0,
        [&](double, const auto&, const auto&) { return Eigen::VectorXd::Zero(2).eval(); }, options,
        out);
    INFO("vertical " << vertical << ": drift " << out.relativeEnergyDrift());
    CHECK(out.time.back() == Approx(1.0));
    CHECK(out.relativeEnergyDrift() < 1e-8);
  }
}

TEST_CASE("nonlinear rotating cantilever: the Southwell coefficient of its first mode",
          "[nonlinear]") {
  // A uniform cantilever spinning slowly at a constant rate Omega about its root, bending in
  // the plane of rotation: omega_1^2 = omega_1,0^2 + (K_1 - 1) Omega^2, with the classical
  // Southwell coefficient K_1 = 1.193 of the first mode of a uniform cantilever at zero hub
  // radius (the tension rho Omega^2 (l^2 - x^2) / 2) and the -1 of in-plane motion. The joint
  // is held at the constant rate (its row dropped); the deflection rows linearised about
  // delta = 0 give the stiffness K + d h_delta / d delta.
  ArmParameters p;
  LinkParameters link;
  link.length = 1.0;
  link.density = 1.0;
  link.rigidity = 1.0;
  link.hubInertia = 1.0;
  link.modes = 6;
  p.links = {link};
  p.model = ArmModel::Nonlinear;
  const DynamicArm arm(p);
  const int M = link.modes;
  const double Omega = 0.05, omega0 = arm.modeSet(0).omega()(0);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(1 + M), qd = q;
  qd(0) = Omega;
  Eigen::MatrixXd stiffness = arm.stiffness().tail(M).asDiagonal();
  for (int k = 0; k < M; ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(1 + k) += 1e-4;
    qm(1 + k) -= 1e-4;
    stiffness.col(k) += (bias(arm, qp, qd) - bias(arm, qm, qd)).tail(M) / 2e-4;
  }
  const Eigen::MatrixXd mass = inertia(arm, q).bottomRightCorner(M, M);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> eig(
      0.5 * (stiffness + stiffness.transpose()), mass);
  const double k1 = (eig.eigenvalues()(0) - omega0 * omega0) / (Omega * Omega) + 1.0;
  INFO("Southwell coefficient " << k1);
  CHECK(k1 == Approx(1.193).margin(1e-3));
  // the first-order model has no such term: its deflection rows do not depend on delta here
  ArmParameters pf = p;
  pf.model = ArmModel::FirstOrder;
  const DynamicArm firstOrder(pf);
  Eigen::VectorXd qp = q;
  qp(1) = 1e-3;
  CHECK((bias(firstOrder, qp, qd) - bias(firstOrder, q, qd)).tail(M).cwiseAbs().maxCoeff() < 1e-12);
}

TEST_CASE("nonlinear Fig. 9 converges in the number of modes where the first-order model fails",
          "[nonlinear][slow]") {
  const PaperRun fig9 = paperRuns()[4];
  for (double amplitude : {0.2, 1.0}) {
    std::vector<Eigen::Vector3d> at1, at2;  // (theta1, tip x, tip y) at t = 1 s and 2 s
    // 1.0 N m runs to 2 s, not converged at 8 modes: it is run up to 6 (the 8-mode run alone
    // takes about 10 s at -O1)
    const std::vector<int> modeCounts =
        amplitude < 0.5 ? std::vector<int>{2, 3, 4, 6, 8} : std::vector<int>{2, 4, 6};
    for (int modes : modeCounts) {
      const DynamicArm arm(nonlinear(deLucaSiciliano1991Arm(modes)));
      const auto torque = TorqueProfile<Eigen::Dynamic>::bangBang(
          Eigen::VectorXd::Constant(2, amplitude), fig9.switchTime, fig9.stopTime);
      CvodeOptions options;
      options.outputStep = 0.5;
      Trajectory<DynamicArm> out;
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.coordinates());
      REQUIRE_NOTHROW(
          simulateCvode(arm, zero, zero, torque, options, out, torque.discontinuities()));
      REQUIRE(out.time.back() == Approx(2.0));
      at1.emplace_back(out.q[2](0), out.tip[2](0), out.tip[2](1));
      at2.emplace_back(out.q[4](0), out.tip[4](0), out.tip[4](1));
      CHECK(out.tip.back().norm() <= 1.0);
    }
    if (amplitude > 0.5) continue;
    INFO("amplitude " << amplitude << ": 6 -> 8 modes at 1 s " << (at1[4] - at1[3]).transpose()
                      << ", at 2 s " << (at2[4] - at2[3]).transpose());
    for (const auto* at : {&at1, &at2}) {
      const Eigen::Vector3d change = (*at)[4] - (*at)[3];
      CHECK(std::abs(change(0)) < 1e-3);
      CHECK(change.tail<2>().norm() < 1e-3);
    }
  }
  // the first-order model with 4 modes stops, and says why
  const DynamicArm arm(deLucaSiciliano1991Arm(4));
  const auto torque = TorqueProfile<Eigen::Dynamic>::bangBang(Eigen::VectorXd::Constant(2, 0.2),
                                                              fig9.switchTime, fig9.stopTime);
  CvodeOptions options;
  options.outputStep = 0.01;
  Trajectory<DynamicArm> out;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(arm.coordinates());
  try {
    simulateCvode(arm, zero, zero, torque, options, out, torque.discontinuities());
    FAIL("the first-order model ran through");
  } catch (const IntegrationError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("B(q) is not positive definite at t = ") != std::string::npos);
    CHECK(what.find("try model: geometrically_exact") != std::string::npos);  // (0.103 of l)
    CHECK(e.time() < 2.0);
  }
}

TEST_CASE("nonlinear fixed-size and dynamic arms agree; the kernel is refused", "[nonlinear]") {
  const ArmParameters p = nonlinear(deLucaSiciliano1991Arm(2));
  const Arm<2, 2> fixed(p);
  const DynamicArm dynamic(p);
  std::mt19937 rng(18);
  const Eigen::VectorXd q = randomState(rng, dynamic, 0.4);
  const Eigen::VectorXd qd =
      test::randomCoordinates<Eigen::VectorXd>(rng, 2, dynamic.coordinates(), 1.0);
  const Arm<2, 2>::Vector qf = q, qdf = qd;
  const Eigen::Vector2d u(0.3, -0.1);
  CHECK_FALSE(fixed.usesGeneratedKernel());
  CHECK_THROWS_WITH(createData<plan::Kernel>(fixed), Catch::Contains("first-order model only"));
  CHECK(relativeError(inertia(fixed, qf), inertia(dynamic, q)) < 1e-14);
  CHECK(relativeError(bias(fixed, qf, qdf), bias(dynamic, q, qd)) < 1e-14);
  CHECK(relativeError(forwardDynamics(fixed, qf, qdf, u), forwardDynamics(dynamic, q, qd, u)) <
        1e-13);
  CHECK(relativeError(tipJacobian(fixed, qf), tipJacobian(dynamic, q)) < 1e-14);
  CHECK_THROWS_AS(regressorLayout(dynamic), InvalidParameter);
}

TEST_CASE("nonlinear statics, linearisation and arm modes", "[nonlinear]") {
  // horizontal: at zero deflection B and K are the first-order model's, so are the arm modes
  const DynamicArm first(deLucaSiciliano1991Arm(3)), second(nonlinear(deLucaSiciliano1991Arm(3)));
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(first.coordinates());
  q0(1) = 0.7;
  for (bool clamped : {true, false}) {
    const ArmModes a = armModes(first, q0, clamped), b = armModes(second, q0, clamped);
    CHECK(relativeError(b.frequencyHz, a.frequencyHz) < 1e-10);
  }
  // vertical: the arm held under gravity; the equilibrium satisfies K q + g(q) = Q u and is close
  // to the first-order one (sag 1.2 cm on 0.5 m links: second-order terms ~1e-3); with the joints
  // clamped its modes are stable and close to the first-order model's
  ArmParameters p = test::verticalPaperArm(3);
  const DynamicArm firstV(p);
  p.model = ArmModel::Nonlinear;
  const DynamicArm secondV(p);
  const Eigen::Vector2d theta(0.3, -0.2);
  const auto eq = holdingEquilibrium(secondV, theta);
  const auto eqFirst = holdingEquilibrium(firstV, theta);
  Eigen::VectorXd residual =
      secondV.stiffness().cwiseProduct(eq.q) + generalizedGravity(secondV, eq.q);
  residual.head(2) -= eq.u;
  CHECK(residual.cwiseAbs().maxCoeff() < 1e-9 * eq.u.cwiseAbs().maxCoeff());
  const int M = secondV.coordinates() - 2;
  CHECK(relativeError(Eigen::VectorXd(eq.q.tail(M)), Eigen::VectorXd(eqFirst.q.tail(M))) < 2e-2);
  CHECK(relativeError(Eigen::VectorXd(eq.q.tail(M)), Eigen::VectorXd(eqFirst.q.tail(M))) > 1e-6);
  const auto lin = linearize(secondV, eq.q, eq.u);  // (an equilibrium: does not throw)
  CHECK(lin.A.allFinite());
  const ArmModes clampedSecond = armModes(secondV, eq.q, true);
  const ArmModes clampedFirst = armModes(firstV, eqFirst.q, true);
  CHECK(clampedSecond.frequencyHz.minCoeff() > 0.0);
  CHECK(relativeError(clampedSecond.frequencyHz, clampedFirst.frequencyHz) < 1e-2);
  CHECK(relativeError(clampedSecond.frequencyHz, clampedFirst.frequencyHz) > 1e-8);
}

TEST_CASE("validity check and forward dynamics status where the first-order model breaks",
          "[nonlinear][validity]") {
  const ArmParameters p = deLucaSiciliano1991Arm(3);
  const DynamicArm first(p), second(nonlinear(p));
  std::mt19937 rng(19);
  Eigen::VectorXd q;
  int tries = 0;
  do {
    q = randomState(rng, first, 1.0);
  } while (inertiaPositiveDefinite(first, q) && ++tries < 10000);
  REQUIRE_FALSE(inertiaPositiveDefinite(first, q));
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(q.size());
  const Eigen::Vector2d u(0.1, 0.1);
  Eigen::VectorXd qdd;
  CHECK_FALSE(forwardDynamics(first, q, qd, u, qdd));
  CHECK(qdd.hasNaN());
  const ModelValidity bad = modelValidity(first, q);
  CHECK_FALSE(bad.positiveDefinite());
  CHECK(bad.eigenvalueRatio() == 0.0);
  CHECK(bad.maxRelativeDeflection > 0.05);
  // the nonlinear model at the same state
  CHECK(forwardDynamics(second, q, qd, u, qdd));
  CHECK(qdd.allFinite());
  const ModelValidity good = modelValidity(second, q);
  CHECK(good.positiveDefinite());
  CHECK(good.eigenvalueRatio() > 0.0);
  CHECK(good.maxRelativeDeflection == bad.maxRelativeDeflection);
  // and at rest both are valid, with the same eigenvalues
  const Eigen::VectorXd rest = Eigen::VectorXd::Zero(q.size());
  CHECK(modelValidity(first, rest).minEigenvalue ==
        Approx(modelValidity(second, rest).minEigenvalue).epsilon(1e-8));
  CHECK(modelValidity(first, rest).worstLink == 0);
}
