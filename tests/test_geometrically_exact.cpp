// The geometrically exact model (docs/models.md) against independent computations: B by
// brute-force quadrature of J^T rho J over the link points, h against the Christoffel symbols of
// B by finite differences, the other models in the small-deflection limit (fitted slopes), the
// quadrature's doubling, inextensibility, positive definiteness at any slope, the gradient of
// the potential, energy conservation, and the exact statics of a cantilever (the elastica, by a
// boundary-value solve checked against its closed form in elliptic integrals).
#include <Eigen/Cholesky>
#include <boost/math/quadrature/gauss.hpp>
#include <boost/math/special_functions/ellint_1.hpp>
#include <boost/math/special_functions/ellint_2.hpp>
#include <boost/math/tools/roots.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "flexlink/simulate/cvode.hpp"
#include "reference_models.hpp"
#include "support.hpp"

using namespace flexlink;
using test::bruteForceInertia;
using test::christoffelBias;
using test::fittedSlope;
using test::relativeError;

namespace {

ArmParameters exact(ArmParameters p) {
  p.model = ArmModel::GeometricallyExact;
  return p;
}

/// A random state whose largest link slope |psi_i(x)| is up to `slope` rad on every link.
Eigen::VectorXd randomState(std::mt19937& rng, const DynamicArm& arm, double slope) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(-1.0, 1.0);
  Eigen::VectorXd q(arm.coordinates());
  for (int i = 0; i < arm.links(); ++i) {
    q(i) = angle(rng);
    const int m = arm.modes(i), o = arm.offset(i);
    if (m == 0) continue;
    for (int j = 0; j < m; ++j) q(o + j) = unit(rng) / (j + 1);
    const ExactLinkTerms& L = arm.exactTerms(i);
    const double largest = (L.slope * q.segment(o, m)).cwiseAbs().maxCoeff();
    q.segment(o, m) *= slope * std::abs(unit(rng)) / largest;
  }
  return q;
}

/// Scales the deflections of q so that the largest slope of every link is exactly `slope`.
Eigen::VectorXd withSlope(const DynamicArm& arm, Eigen::VectorXd q, double slope) {
  for (int i = 0; i < arm.links(); ++i) {
    const int m = arm.modes(i), o = arm.offset(i);
    if (m == 0) continue;
    const double largest = (arm.exactTerms(i).slope * q.segment(o, m)).cwiseAbs().maxCoeff();
    q.segment(o, m) *= slope / largest;
  }
  return q;
}

/// The exact elastica of a horizontal cantilever (clamped at s = 0, psi(0) = 0) under a
/// distributed weight w [N/m] and a tip load P [N], both downward:
///   EI psi'' = (w (L - s) + P) cos psi,  psi'(L) = 0,
/// by shooting on psi'(0) (bracketed: 0 and the linear root moment) with RK4 in s.
Eigen::Vector2d elasticaTip(double L, double EI, double w, double P, int steps = 20000) {
  const auto shoot = [&](double kappa0, Eigen::Vector2d* tip) {
    Eigen::Vector4d y(0.0, kappa0, 0.0, 0.0);  // psi, psi', x, y
    const auto f = [&](double s, const Eigen::Vector4d& z) {
      return Eigen::Vector4d(z(1), (w * (L - s) + P) * std::cos(z(0)) / EI, std::cos(z(0)),
                             std::sin(z(0)));
    };
    const double h = L / steps;
    for (int k = 0; k < steps; ++k) {
      const double s = k * h;
      const Eigen::Vector4d k1 = f(s, y), k2 = f(s + h / 2, y + h / 2 * k1),
                            k3 = f(s + h / 2, y + h / 2 * k2), k4 = f(s + h, y + h * k3);
      y += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    if (tip) *tip = y.tail<2>();
    return y(1);
  };
  const double linear = -(0.5 * w * L * L + P * L) / EI;
  boost::uintmax_t iterations = 200;
  const auto root =
      boost::math::tools::toms748_solve([&](double k) { return shoot(k, nullptr); }, linear, 0.0,
                                        boost::math::tools::eps_tolerance<double>(50), iterations);
  Eigen::Vector2d tip;
  shoot(0.5 * (root.first + root.second), &tip);
  return tip;
}

/// The tip of a cantilever under a tip load P alone in closed form (Bisshopp and Drucker 1945):
/// with the tip angle phi0, k^2 = (1 + sin phi0) / 2, sin phi1 = 1 / (k sqrt 2):
///   sqrt(P L^2 / EI) = K(k) - F(k, phi1),  x = sqrt(2 EI sin phi0 / P),
///   y = -sqrt(EI / P) (K(k) - F(k, phi1) - 2 (E(k) - E(k, phi1))).
Eigen::Vector2d ellipticTip(double L, double EI, double P) {
  using boost::math::ellint_1;
  using boost::math::ellint_2;
  const auto modulus = [](double phi0) { return std::sqrt(0.5 * (1.0 + std::sin(phi0))); };
  const auto phi1 = [](double k) { return std::asin(1.0 / (k * std::sqrt(2.0))); };
  const double target = std::sqrt(P * L * L / EI);
  const auto residual = [&](double phi0) {
    const double k = modulus(phi0);
    return ellint_1(k) - ellint_1(k, phi1(k)) - target;
  };
  boost::uintmax_t iterations = 200;
  const auto root = boost::math::tools::toms748_solve(
      residual, 1e-9, M_PI / 2 - 1e-4, boost::math::tools::eps_tolerance<double>(50), iterations);
  const double phi0 = 0.5 * (root.first + root.second), k = modulus(phi0), p1 = phi1(k);
  return {
      std::sqrt(2.0 * EI * std::sin(phi0) / P),
      -std::sqrt(EI / P) * (ellint_1(k) - ellint_1(k, p1) - 2.0 * (ellint_2(k) - ellint_2(k, p1)))};
}

}  // namespace

TEST_CASE("geometrically exact B equals brute-force quadrature of J^T rho J",
          "[geometrically_exact]") {
  std::mt19937 rng(21);
  for (const std::vector<int>& modes : {std::vector<int>{2}, {1, 3}, {2, 2}, {3, 0, 2}, {4, 4}}) {
    const DynamicArm arm(exact(test::randomArm(rng, modes)));
    for (int trial = 0; trial < 2; ++trial) {
      const Eigen::VectorXd q = randomState(rng, arm, 1.5);
      INFO("links " << modes.size() << " trial " << trial);
      CHECK(relativeError(inertia(arm, q), bruteForceInertia(arm, q)) < 1e-11);
    }
  }
}

TEST_CASE("geometrically exact point Jacobians are the derivatives of the positions",
          "[geometrically_exact]") {
  std::mt19937 rng(22);
  const DynamicArm arm(exact(test::randomArm(rng, {3, 2, 2})));
  const Eigen::VectorXd q = randomState(rng, arm, 1.2);
  for (int link = 0; link < arm.links(); ++link) {
    for (double fraction : {0.37, 1.0}) {
      const double x = fraction * arm.link(link).length;
      Eigen::MatrixXd J(2, arm.coordinates());
      pointJacobian(arm, link, x, q, J);
      CHECK(relativeError(J, test::pointJacobianByDifferences(arm, link, x, q)) < 1e-8);
    }
  }
  const int last = arm.links() - 1;
  CHECK(relativeError(tipPosition(arm, q), pointPosition(arm, last, arm.link(last).length, q)) <
        1e-14);
  Eigen::MatrixXd J(2, arm.coordinates());
  pointJacobian(arm, last, arm.link(last).length, q, J);
  CHECK(relativeError(Eigen::MatrixXd(tipJacobian(arm, q)), J) < 1e-14);
}

TEST_CASE("geometrically exact h is the Christoffel form of its B; C qd = h, Bdot - 2C skew",
          "[geometrically_exact]") {
  std::mt19937 rng(23);
  for (const std::vector<int>& modes : {std::vector<int>{3}, {2, 2}, {1, 2, 3}}) {
    const DynamicArm arm(exact(test::randomArm(rng, modes)));
    for (int trial = 0; trial < 2; ++trial) {
      const Eigen::VectorXd q = randomState(rng, arm, 1.5);
      const Eigen::VectorXd qd =
          test::randomCoordinates<Eigen::VectorXd>(rng, arm.links(), arm.coordinates(), 2.0);
      const Eigen::VectorXd h = bias(arm, q, qd);
      CHECK(relativeError(h, christoffelBias(arm, q, qd)) < 1e-7);
      const Eigen::MatrixXd C = coriolisMatrix(arm, q, qd);
      CHECK(relativeError(Eigen::VectorXd(C * qd), h) < 1e-12);
      const Eigen::MatrixXd S = inertiaRate(arm, q, qd) - 2 * C;
      CHECK((S + S.transpose()).cwiseAbs().maxCoeff() < 1e-12 * C.cwiseAbs().maxCoeff());
    }
  }
}

TEST_CASE("geometrically exact gravity is the gradient of its potential", "[geometrically_exact]") {
  std::mt19937 rng(24);
  ArmParameters p = exact(test::randomArm(rng, {3, 2}));
  p.gravity = {1.5, -9.81};
  const DynamicArm arm(p);
  const Eigen::VectorXd q = randomState(rng, arm, 1.4);
  Eigen::VectorXd fd(arm.coordinates());
  for (int k = 0; k < arm.coordinates(); ++k) {
    Eigen::VectorXd qp = q, qm = q;
    qp(k) += 1e-6;
    qm(k) -= 1e-6;
    fd(k) = (gravitationalEnergy(arm, qp) - gravitationalEnergy(arm, qm)) / 2e-6;
  }
  CHECK(relativeError(generalizedGravity(arm, q), fd) < 1e-8);
}

TEST_CASE("geometrically exact model meets the others to second order at small deflections",
          "[geometrically_exact]") {
  // Deflections and their rates scaled by s. Against the first-order model the differences are
  // those of the nonlinear model (test_nonlinear): O(s^2) in B's joint block, the joint rows of
  // h and the tip; O(s) in B's deflection columns and h's deflection rows (the foreshortening).
  // Against the nonlinear model, exact to second order in the slopes (w differs by
  // -i integral psi^3 / 6 + O(psi^4)): the joint block of B, the joint rows of h and the tip by
  // O(s^3), the deflection columns and rows by O(s^2).
  std::mt19937 rng(25);
  for (const std::vector<int>& modes : {std::vector<int>{2, 2}, {3, 1}, {1, 2, 2}}) {
    const ArmParameters base = test::randomArm(rng, modes);
    ArmParameters nonlinear = base;
    nonlinear.model = ArmModel::Nonlinear;
    const DynamicArm ge(exact(base)), nl(nonlinear), fo(base);
    const int n = ge.links(), N = ge.coordinates(), M = N - n;
    const Eigen::VectorXd q0 = randomState(rng, ge, 0.3);
    const Eigen::VectorXd qd0 = test::randomCoordinates<Eigen::VectorXd>(rng, n, N, 1.0);
    struct Difference {
      std::vector<double> joint, deflection, hJoint, hDeflection, tip;
    } first, second;
    std::vector<double> scales;
    for (double s = 1e-2; s > 1e-3; s /= 2) {  // (the O(s^3) differences stay above rounding)
      Eigen::VectorXd q = q0, qd = qd0;
      q.tail(M) *= s;
      qd.tail(M) *= s;
      scales.push_back(s);
      for (auto [other, d] : {std::pair{&fo, &first}, std::pair{&nl, &second}}) {
        const Eigen::MatrixXd dB = inertia(ge, q) - inertia(*other, q);
        const Eigen::VectorXd dh = bias(ge, q, qd) - bias(*other, q, qd);
        d->joint.push_back(dB.topLeftCorner(n, n).cwiseAbs().maxCoeff());
        d->deflection.push_back(dB.rightCols(M).cwiseAbs().maxCoeff());
        d->hJoint.push_back(dh.head(n).cwiseAbs().maxCoeff());
        d->hDeflection.push_back(dh.tail(M).cwiseAbs().maxCoeff());
        d->tip.push_back((tipPosition(ge, q) - tipPosition(*other, q)).norm());
      }
    }
    INFO("links " << modes.size() << "; slopes to first order: B joints "
                  << fittedSlope(scales, first.joint) << ", B deflections "
                  << fittedSlope(scales, first.deflection) << ", h joints "
                  << fittedSlope(scales, first.hJoint) << ", h deflections "
                  << fittedSlope(scales, first.hDeflection) << ", tip "
                  << fittedSlope(scales, first.tip) << "; to nonlinear: B joints "
                  << fittedSlope(scales, second.joint) << ", B deflections "
                  << fittedSlope(scales, second.deflection) << ", h joints "
                  << fittedSlope(scales, second.hJoint) << ", h deflections "
                  << fittedSlope(scales, second.hDeflection) << ", tip "
                  << fittedSlope(scales, second.tip));
    CHECK(std::abs(fittedSlope(scales, first.joint) - 2.0) < 0.1);
    CHECK(std::abs(fittedSlope(scales, first.deflection) - 1.0) < 0.1);
    CHECK(std::abs(fittedSlope(scales, first.hJoint) - 2.0) < 0.1);
    CHECK(std::abs(fittedSlope(scales, first.hDeflection) - 1.0) < 0.1);
    CHECK(std::abs(fittedSlope(scales, first.tip) - 2.0) < 0.1);
    CHECK(fittedSlope(scales, second.joint) > 2.8);
    CHECK(std::abs(fittedSlope(scales, second.deflection) - 2.0) < 0.1);
    CHECK(fittedSlope(scales, second.hJoint) > 2.8);
    CHECK(std::abs(fittedSlope(scales, second.hDeflection) - 2.0) < 0.1);
    CHECK(fittedSlope(scales, second.tip) > 2.8);
    Eigen::VectorXd q = q0;
    q.tail(M).setZero();
    CHECK(relativeError(inertia(ge, q), inertia(fo, q)) < 1e-13);
    CHECK(relativeError(tipPosition(ge, q), tipPosition(fo, q)) < 1e-14);
  }
}

TEST_CASE("geometrically exact quadrature: doubling the panels changes B and h by < 1e-10",
          "[geometrically_exact]") {
  std::mt19937 rng(26);
  for (const std::vector<int>& modes :
       {std::vector<int>{1}, {8}, {2, 2}, {6, 3}, {1, 4, 6}, {0, 5, 2}}) {
    ArmParameters p = exact(test::randomArm(rng, modes));
    p.gravity = {0.0, -9.81};
    const DynamicArm arm(p);
    p.quadratureRefinement = 2;
    const DynamicArm doubled(p);
    for (int i = 0; i < arm.links(); ++i) {
      if (modes[static_cast<std::size_t>(i)] == 0) continue;
      CHECK(doubled.exactTerms(i).panels == 2 * arm.exactTerms(i).panels);
      CHECK(arm.exactTerms(i).quadratureChange <= 1e-11);
    }
    for (int trial = 0; trial < 4; ++trial) {
      const Eigen::VectorXd q = withSlope(arm, randomState(rng, arm, 1.0), 1.5);
      const Eigen::VectorXd qd =
          test::randomCoordinates<Eigen::VectorXd>(rng, arm.links(), arm.coordinates(), 2.0);
      INFO("links " << modes.size() << ", first link's panels " << arm.exactTerms(0).panels);
      CHECK(relativeError(inertia(arm, q), inertia(doubled, q)) < 1e-10);
      CHECK(relativeError(bias(arm, q, qd), bias(doubled, q, qd)) < 1e-10);
      CHECK(relativeError(generalizedGravity(arm, q), generalizedGravity(doubled, q)) < 1e-10);
    }
  }
}

TEST_CASE("geometrically exact links are inextensible at any deflection", "[geometrically_exact]") {
  // The arc length of each half of every link, from its points (chord sums over 1000 and 2000
  // pieces, Richardson-extrapolated: error O(N^-4)), is half the link's length.
  std::mt19937 rng(27);
  const DynamicArm arm(exact(test::randomArm(rng, {6, 3, 4})));
  double worst = 0.0;
  for (int trial = 0; trial < 3; ++trial) {
    const Eigen::VectorXd q = withSlope(arm, randomState(rng, arm, 1.0), 1.5);
    for (int i = 0; i < arm.links(); ++i) {
      const double L = arm.link(i).length;
      for (double a : {0.0, 0.5 * L}) {
        const auto chords = [&](int pieces) {
          double sum = 0.0;
          Eigen::Vector2d previous = pointPosition(arm, i, a, q);
          for (int k = 1; k <= pieces; ++k) {
            const Eigen::Vector2d p = pointPosition(arm, i, a + 0.5 * L * k / pieces, q);
            sum += (p - previous).norm();
            previous = p;
          }
          return sum;
        };
        const double coarse = chords(1000), fine = chords(2000);
        const double length = fine + (fine - coarse) / 3.0;
        worst = std::max(worst, std::abs(length - 0.5 * L) / L);
      }
    }
  }
  INFO("arc length off by " << worst << " of the link's length");
  CHECK(worst < 1e-11);
}

TEST_CASE("geometrically exact B is positive definite on 10^4 states, slopes up to pi/2",
          "[geometrically_exact]") {
  std::mt19937 rng(28);
  std::uniform_int_distribution<int> links(1, 3), modes(1, 6);
  int states = 0, definite = 0;
  while (states < 10000) {
    std::vector<int> m(static_cast<std::size_t>(links(rng)));
    for (int& x : m) x = modes(rng);
    const DynamicArm arm(exact(test::randomArm(rng, m)));
    for (int trial = 0; trial < 250; ++trial, ++states) {
      const Eigen::VectorXd q = randomState(rng, arm, M_PI / 2);
      const Eigen::LLT<Eigen::MatrixXd> llt(inertia(arm, q));
      if (llt.info() == Eigen::Success &&
          llt.matrixL().toDenseMatrix().diagonal().minCoeff() > 0.0) {
        ++definite;
      }
    }
  }
  CHECK(definite == states);
}

TEST_CASE("geometrically exact free motion with slopes near 1 rad conserves energy",
          "[geometrically_exact]") {
  for (bool vertical : {false, true}) {
    ArmParameters p = exact(deLucaSiciliano1991Arm(3));
    if (vertical) p.gravity = {0.0, -9.81};
    const DynamicArm arm(p);
    Eigen::VectorXd q0 = Eigen::VectorXd::Zero(arm.coordinates()), qd0 = q0;
    q0(1) = 0.8;
    q0(2) = 1.0;
    q0(5) = -0.4;
    q0 = withSlope(arm, q0, 1.0);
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

TEST_CASE("the elastica solver reproduces the closed form of a tip-loaded cantilever",
          "[geometrically_exact][elastica]") {
  for (double alpha : {0.5, 2.0, 5.0, 10.0}) {  // P L^2 / EI
    const double L = 0.5, EI = 1.0, P = alpha * EI / (L * L);
    const Eigen::Vector2d shot = elasticaTip(L, EI, 0.0, P), closed = ellipticTip(L, EI, P);
    INFO("P L^2 / EI = " << alpha << ": tip " << closed.transpose() << ", solver off by "
                         << (shot - closed).norm());
    CHECK((shot - closed).norm() < 1e-10 * L);
  }
}

TEST_CASE("geometrically exact statics: a cantilever under gravity is the exact elastica",
          "[geometrically_exact][elastica]") {
  // One link held horizontal in a vertical plane, loaded by its own weight w = rho g and a tip
  // mass (P = m_p g); load parameter (w L^3 + P L^2) / EI from 1 to 10. The tip of
  // holdingEquilibrium converges to the elastica's as modes are added.
  const double L = 0.5, rho = 0.2, g = 9.81, tipMass = 0.1;
  const double w = rho * g, P = tipMass * g;
  for (double load : {1.0, 4.0, 10.0}) {
    const double EI = (w * L * L * L + P * L * L) / load;
    const Eigen::Vector2d reference = elasticaTip(L, EI, w, P);
    std::vector<double> errors;
    for (int modes : {2, 4, 8, 12}) {
      ArmParameters p;
      LinkParameters link;
      link.length = L;
      link.density = rho;
      link.rigidity = EI;
      link.hubMass = 1.0;
      link.hubInertia = 0.1;
      link.modes = modes;
      p.links = {link};
      p.payload = {tipMass, 0.0};
      p.gravity = {0.0, -g};
      p.model = ArmModel::GeometricallyExact;
      const DynamicArm arm(p);
      const auto eq = holdingEquilibrium(arm, Eigen::VectorXd::Zero(1));
      errors.push_back((tipPosition(arm, eq.q) - reference).norm() / L);
      INFO("load " << load << ", " << modes << " modes: tip " << tipPosition(arm, eq.q).transpose()
                   << " (elastica " << reference.transpose() << "), error / L " << errors.back());
      CHECK(eq.residual < 1e-9);
    }
    INFO("load " << load << ": errors / L " << errors[0] << " " << errors[1] << " " << errors[2]
                 << " " << errors[3]);
    CHECK(errors[1] < errors[0]);
    CHECK(errors[2] < errors[1]);
    CHECK(errors[3] < 1e-6);
  }
}

TEST_CASE("geometrically exact fixed-size and dynamic arms agree", "[geometrically_exact]") {
  const ArmParameters p = exact(deLucaSiciliano1991Arm(2));
  const Arm<2, 2> fixed(p);
  const DynamicArm dynamic(p);
  std::mt19937 rng(29);
  const Eigen::VectorXd q = randomState(rng, dynamic, 1.2);
  const Eigen::VectorXd qd = Eigen::VectorXd::LinSpaced(6, -1.0, 2.0);
  const Arm<2, 2>::Vector qf = q, qdf = qd;
  CHECK(relativeError(Eigen::MatrixXd(inertia(fixed, qf)), inertia(dynamic, q)) < 1e-14);
  CHECK(relativeError(Eigen::VectorXd(bias(fixed, qf, qdf)), bias(dynamic, q, qd)) < 1e-14);
  auto data = createData(dynamic);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(2, 0.3);
  REQUIRE(forwardDynamics(dynamic, data, q, qd, u));
  CHECK(relativeError(data.qdd, forwardDynamics(dynamic, q, qd, u)) < 1e-12);
  CHECK(relativeError(Eigen::VectorXd(forwardDynamics(fixed, qf, qdf, Eigen::Vector2d(u))),
                      data.qdd) < 1e-12);
}

TEST_CASE("the first-order model's failure names the model for the deflections",
          "[geometrically_exact]") {
  const DynamicArm arm(deLucaSiciliano1991Arm(2));
  Eigen::VectorXd q = Eigen::VectorXd::Zero(arm.coordinates());
  const double tip = arm.tipValues()(2);  // phi_11(l_1): q(2) = y / tip gives y_1(l_1) = y
  q(2) = 0.05 / tip;                      // a tenth of the 0.5 m link
  q(2) = 0.04 / tip;                      // 0.08 of it
  CHECK(detail::indefiniteInertiaReason(arm, q).find("try model: nonlinear, or") !=
        std::string::npos);
  q(2) = 0.3 / tip;  // 0.6 of it
  const std::string far = detail::indefiniteInertiaReason(arm, q);
  INFO(far);
  CHECK(far.find("try model: geometrically_exact") != std::string::npos);
  CHECK(far.find("0.600000") != std::string::npos);
  ArmParameters p = deLucaSiciliano1991Arm(2);
  p.model = ArmModel::GeometricallyExact;
  CHECK(detail::indefiniteInertiaReason(DynamicArm(p), q).find("lost rank") != std::string::npos);
}
