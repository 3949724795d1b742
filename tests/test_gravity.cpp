// Gravity in the plane of motion: potential, gradient, stiffness, equilibria, energy.
#include <boost/math/quadrature/gauss.hpp>
#include <catch2/catch.hpp>

#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/inputs.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "support.hpp"

using namespace flexlink;

namespace {

/// U = -g . (integral of p dm) by quadrature over the exact kinematics of kinematics.hpp
/// (links by 20-point Gauss-Legendre on 8 panels, hubs and payload as points).
template <class ArmT>
double quadraturePotential(const ArmT& arm, const typename ArmT::Vector& q) {
  const Eigen::Vector2d g(arm.gravity().real(), arm.gravity().imag());
  const auto joints = jointPositions(arm, q);
  double U = 0.0;
  for (int i = 0; i < arm.links(); ++i) {
    const LinkParameters& L = arm.link(i);
    for (int panel = 0; panel < 8; ++panel) {
      const double a = L.length * panel / 8.0, b = L.length * (panel + 1) / 8.0;
      U -= L.density * boost::math::quadrature::gauss<double, 20>::integrate(
                           [&](double x) { return g.dot(pointPosition(arm, i, x, q)); }, a, b);
    }
    U -= L.hubMass * g.dot(joints.col(i));
  }
  U -= arm.parameters().payload.mass * g.dot(joints.col(arm.links()));
  return U;
}

}  // namespace

TEST_CASE("gravitational potential equals quadrature of the kinematics to first order",
          "[gravity]") {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    ArmParameters p = test::randomArm(rng, {2, 3, 1});
    p.gravity = {std::uniform_real_distribution<double>(-5, 5)(rng), -9.81};
    const Arm<3, 2, 3, 1> arm(p);
    using V = Arm<3, 2, 3, 1>::Vector;
    V q = test::randomCoordinates<V>(rng, 3, arm.coordinates(), 0.0);
    // zero deflections: exact
    CHECK(gravitationalEnergy(arm, q) ==
          Approx(quadraturePotential(arm, q)).epsilon(1e-13).margin(1e-13));
    // first order: the deflection gradient equals central differences of the exact potential
    const V g = generalizedGravity(arm, q);
    for (int k = 3; k < arm.coordinates(); ++k) {
      V qp = q, qm = q;
      qp(k) += 1e-5;
      qm(k) -= 1e-5;
      const double fd = (quadraturePotential(arm, qp) - quadraturePotential(arm, qm)) / 2e-5;
      CHECK(g(k) == Approx(fd).epsilon(1e-7).margin(1e-9));
    }
    // and the remainder is second order: halving the deflections quarters the difference
    const V shape = test::randomCoordinates<V>(rng, 3, arm.coordinates(), 1.0);
    V q1 = q, q2 = q;
    q1.tail(arm.coordinates() - 3) = 0.02 * shape.tail(arm.coordinates() - 3);
    q2.tail(arm.coordinates() - 3) = 0.01 * shape.tail(arm.coordinates() - 3);
    const double e1 = gravitationalEnergy(arm, q1) - quadraturePotential(arm, q1);
    const double e2 = gravitationalEnergy(arm, q2) - quadraturePotential(arm, q2);
    CHECK(e1 / e2 == Approx(4.0).epsilon(0.05));
  }
}

TEST_CASE("g(q) and dg/dq equal finite differences of U and g", "[gravity]") {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    ArmParameters p = test::randomArm(rng, {2, 1, 3});
    p.gravity = {1.5, -9.81};
    const Arm<3, 2, 1, 3> arm(p);
    using V = Arm<3, 2, 1, 3>::Vector;
    const V q = test::randomCoordinates<V>(rng, 3, arm.coordinates(), 0.1);
    const V g = generalizedGravity(arm, q);
    const auto H = gravityStiffness(arm, q);
    const double h = 1e-6;
    for (int k = 0; k < arm.coordinates(); ++k) {
      V qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      const double fd = (gravitationalEnergy(arm, qp) - gravitationalEnergy(arm, qm)) / (2 * h);
      CHECK(g(k) == Approx(fd).epsilon(1e-7).margin(1e-8));
      const V column = (generalizedGravity(arm, qp) - generalizedGravity(arm, qm)) / (2 * h);
      CHECK(test::relativeError(H.col(k), column) < 1e-7);
    }
    CHECK((H - H.transpose()).cwiseAbs().maxCoeff() == 0.0);
    CHECK(H.bottomRightCorner(arm.coordinates() - 3, arm.coordinates() - 3).isZero(0.0));
  }
  // a horizontal arm has none
  const Arm<2, 2> flat(deLucaSiciliano1991Arm());
  const Arm<2, 2>::Vector q = Arm<2, 2>::Vector::Constant(0.3);
  CHECK(generalizedGravity(flat, q).isZero(0.0));
  CHECK(gravitationalEnergy(flat, q) == 0.0);
}

TEST_CASE("a one-link cantilever bends as the classical beam under its weight", "[gravity]") {
  // horizontal link, joint held: tip deflection rho g l^4 / (8 EI) + m_p g l^3 / (3 EI)
  ArmParameters p = test::verticalPaperArm(8);
  p.links.resize(1);
  p.payload = {0.3, 0.0};
  const LinkParameters& L = p.links[0];
  const double g = 9.81;
  const double classical = -(L.density * g * std::pow(L.length, 4) / (8 * L.rigidity) +
                             p.payload.mass * g * std::pow(L.length, 3) / (3 * L.rigidity));
  const Arm<1, 8> arm(p);
  const auto eq = holdingEquilibrium(arm, Eigen::Matrix<double, 1, 1>::Zero());
  const double tip = tipDeflections(arm, eq.q)(0);
  INFO("tip " << tip << " classical " << classical << " iterations " << eq.iterations);
  CHECK(tip == Approx(classical).epsilon(1e-8));  // measured 1.8e-9 (1 mode: 2e-4)
  // the holding torque is the weight times the moment arm (unchanged to first order)
  CHECK(
      eq.u(0) ==
      Approx(g * (L.density * L.length * L.length / 2 + p.payload.mass * L.length)).epsilon(1e-12));
  CHECK(eq.residual < 1e-12);
  // with fewer modes the static deflection is less accurate (the test can tell)
  ArmParameters p1 = p;
  p1.links[0].modes = 1;
  const Arm<1, 1> coarse(p1);
  const double tip1 =
      tipDeflections(coarse, holdingEquilibrium(coarse, Eigen::Matrix<double, 1, 1>::Zero()).q)(0);
  CHECK(std::abs(tip1 - classical) > 10 * std::abs(tip - classical));
}

TEST_CASE("a stiff link hanging free swings as a compound pendulum", "[gravity]") {
  ArmParameters p = test::verticalPaperArm(2);
  p.links.resize(1);
  p.links[0].rigidity = 1e5;
  const Arm<1, 2> arm(p);
  const auto eq = holdingEquilibrium(arm, Eigen::Matrix<double, 1, 1>::Constant(-M_PI / 2));
  CHECK(std::abs(eq.u(0)) < 1e-12);
  const LinkParameters& L = p.links[0];
  const double m = L.mass(), mp = p.payload.mass;
  const double J =
      L.hubInertia + m * L.length * L.length / 3 + mp * L.length * L.length + p.payload.inertia;
  const double expected = std::sqrt(9.81 * (m * L.length / 2 + mp * L.length) / J) / (2 * M_PI);
  const ArmModes modes = armModes(arm, eq.q, false);
  CHECK(modes.frequencyHz(0) == Approx(expected).epsilon(1e-4));
  // upside down it is unstable: a negative (imaginary) frequency
  const auto up = holdingEquilibrium(arm, Eigen::Matrix<double, 1, 1>::Constant(M_PI / 2));
  CHECK(armModes(arm, up.q, false).frequencyHz(0) == Approx(-expected).epsilon(1e-4));
}

TEST_CASE("static equilibria by Newton, checked by simulation", "[gravity]") {
  const Arm<2, 2> arm(test::verticalPaperArm());
  using V = Arm<2, 2>::Vector;
  const Eigen::Vector2d theta(-1.0, 0.4);
  const auto hold = holdingEquilibrium(arm, theta);
  INFO("hold q = " << hold.q.transpose() << ", u = " << hold.u.transpose());
  CHECK(hold.residual < 1e-12 * hold.u.cwiseAbs().maxCoeff());
  CHECK(hold.q.head<2>() == theta);
  CHECK(hold.q.tail<4>().cwiseAbs().maxCoeff() > 1e-3);  // it does bend
  // the arm stays put under the holding torques (RK4, 2 s)
  Trajectory<Arm<2, 2>> tr;
  simulateRk4(arm, hold.q, V::Zero(), TorqueProfile<2>::constant(hold.u), Rk4Options{}, tr);
  double worst = 0.0;
  for (const V& q : tr.q) worst = std::max(worst, (q - hold.q).cwiseAbs().maxCoeff());
  CHECK(worst < 1e-10);
  // a perturbed start drifts away: the check above can fail
  Trajectory<Arm<2, 2>> moved;
  V nudged = hold.q;
  nudged(2) += 1e-3;
  simulateRk4(arm, nudged, V::Zero(), TorqueProfile<2>::constant(hold.u), Rk4Options{}, moved);
  CHECK((moved.q.back() - hold.q).cwiseAbs().maxCoeff() > 1e-5);
  // joints free under those torques: Newton from a distant guess finds the same rest pose
  V guess = hold.q;
  guess.head<2>() += Eigen::Vector2d(0.3, -0.3);
  guess.tail<4>().setZero();
  const auto rest = staticEquilibrium(arm, hold.u, guess);
  CHECK(rest.iterations > 2);
  CHECK((rest.q - hold.q).cwiseAbs().maxCoeff() < 1e-10);
  // the linearisation there matches finite differences of the forward dynamics
  const auto lin = linearize(arm, hold.q, hold.u);
  const double h = 1e-6;
  Eigen::Matrix<double, 12, 12> A;
  for (int k = 0; k < 12; ++k) {
    V qp = hold.q, qm = hold.q, vp = V::Zero(), vm = V::Zero();
    (k < 6 ? qp(k) : vp(k - 6)) += h;
    (k < 6 ? qm(k) : vm(k - 6)) -= h;
    A.col(k) << (vp - vm) / (2 * h),
        (forwardDynamics(arm, qp, vp, hold.u) - forwardDynamics(arm, qm, vm, hold.u)) / (2 * h);
  }
  CHECK(test::relativeError(lin.A, A) < 1e-6);
  CHECK_THROWS_AS(linearize(arm, hold.q, Eigen::Vector2d::Zero()), InvalidParameter);
  // without gravity a free joint under torque has no equilibrium
  const Arm<2, 2> flat(deLucaSiciliano1991Arm());
  CHECK_THROWS_AS(staticEquilibrium(flat, Eigen::Vector2d(0.1, 0.0), V::Zero()), NumericalFailure);
}

TEST_CASE("the undamped arm conserves energy including its weight", "[gravity]") {
  const Arm<2, 2> arm(test::verticalPaperArm());
  using V = Arm<2, 2>::Vector;
  V q0 = V::Zero();
  q0(0) = 0.2;  // released above the horizontal: it falls and swings
  Trajectory<Arm<2, 2>> tr;
  CvodeOptions options;
  options.method = CvodeOptions::Method::Adams;
  options.relativeTolerance = 1e-11;
  options.absoluteTolerance = 1e-13;
  options.outputStep = 0.01;
  simulateCvode(arm, q0, V::Zero(), ZeroTorque<2>{}, options, tr);
  double exchanged = 0.0, drift = 0.0, lowest = 0.0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    lowest = std::min(lowest, tr.q[k](0));
    exchanged = std::max(exchanged, kineticEnergy(arm, tr.q[k], tr.qd[k]));
    drift = std::max(drift, std::abs(tr.energy[k] - tr.energy.front()));
  }
  INFO("kinetic energy reached " << exchanged << " J, energy drift " << drift << " J");
  CHECK(exchanged > 1.0);  // it really fell
  CHECK(drift < 1e-7 * exchanged);
  CHECK(lowest < -1.0);  // swung well below the horizontal
}

TEST_CASE("the paper's explicit model refuses a vertical arm", "[gravity]") {
  const Arm<2, 2> arm(test::verticalPaperArm());
  CHECK_THROWS_WITH(TwoLinkExplicitModel(arm), Catch::Contains("gravity"));
}
