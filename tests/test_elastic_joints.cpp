// Elastic joints and motors (flexlink/joints/): the two-inertia frequency of a rigid link on an
// elastic joint, forward dynamics against the block solve of M(x) x'' = F, the kinetic energy
// against 1/2 xd^T M xd, the rigid limit (the rotor's inertia reflected into the hub) with its
// error falling like 1/k, energy conservation and the power balance under CVODE, for the three
// link models and both rotor couplings.
#include <Eigen/Eigenvalues>
#include <boost/math/tools/roots.hpp>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <vector>

#include "flexlink/flexlink.hpp"
#include "flexlink/joints/elastic_joint_dynamics.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/inputs.hpp"
#include "support.hpp"

using namespace flexlink;
using ElasticArm = ElasticJointArm<DynamicArm>;

namespace {

/// Harmonic-drive-like joints on the paper's arm: k 50 N m/rad, gear 50, rotor 2e-5 kg m^2
/// (the reflected r^2 J_m = 0.05 kg m^2, half the hub's 0.1).
ArmParameters elasticPaperArm(ArmModel model = ArmModel::FirstOrder,
                              RotorCoupling coupling = RotorCoupling::Complete) {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.model = model;
  p.rotorCoupling = coupling;
  JointParameters j;
  j.stiffness = 50.0;
  j.motorInertia = 2e-5;
  j.gearRatio = 50.0;
  for (auto& link : p.links) link.joint = j;
  return p;
}

/// elasticPaperArm with lossy joints (d = 0.05 N m s/rad, viscous and Coulomb motor friction)
/// and structural damping D = structural sqrt(K).
ArmParameters lossyElasticArm(ArmModel model, RotorCoupling coupling, double structural) {
  ArmParameters p = elasticPaperArm(model, coupling);
  p.damping.structural = Damping::Structural::SqrtStiffness;
  p.damping.value = structural;
  for (auto& link : p.links) {
    link.joint->damping = 0.05;
    link.joint->friction = {2e-5, 1e-3, 0.5};
  }
  return p;
}

const ArmModel kModels[] = {ArmModel::FirstOrder, ArmModel::Nonlinear,
                            ArmModel::GeometricallyExact};
const RotorCoupling kCouplings[] = {RotorCoupling::Complete, RotorCoupling::Reduced};

Eigen::VectorXd randomVector(std::mt19937& rng, int size, double scale) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd v(size);
  for (int k = 0; k < size; ++k) v(k) = scale * unit(rng);
  return v;
}

/// A state of the elastic paper arm: joint angles, small deflections, motors near r theta.
void randomState(std::mt19937& rng, const ElasticArm& arm, Eigen::VectorXd& x,
                 Eigen::VectorXd& xd) {
  const int n = arm.links(), N = arm.linkCoordinates();
  x = randomVector(rng, N + n, 0.01);
  x.head(n) = randomVector(rng, n, 1.0);
  x.tail(n) = arm.gearRatio().cwiseProduct(x.head(n)) + randomVector(rng, n, 0.5);
  xd = randomVector(rng, N + n, 0.5);
  xd.tail(n) = arm.gearRatio().cwiseProduct(xd.head(n)) + randomVector(rng, n, 5.0);
}

}  // namespace

TEST_CASE("a rigid link on an elastic joint has the two-inertia frequency", "[joints]") {
  // one rigid link in the horizontal plane: at rest x'' = -M^-1 K x is linear in x, so the
  // columns of -dx''/dx are forward dynamics at unit states, exactly
  for (const RotorCoupling coupling : kCouplings) {
    ArmParameters p;
    LinkParameters link;
    link.length = 0.7;
    link.density = 1.3;
    link.rigidity = 10.0;
    link.hubMass = 2.0;
    link.hubInertia = 0.03;
    link.modes = 0;
    JointParameters j;
    j.stiffness = 180.0;
    j.motorInertia = 3e-5;
    j.gearRatio = 80.0;
    link.joint = j;
    p.links = {link};
    p.payload = {0.4, 0.002};
    p.rotorCoupling = coupling;
    const ElasticArm arm(p);
    REQUIRE(arm.coordinates() == 2);
    const double Jl = link.hubInertia + link.density * std::pow(link.length, 3) / 3.0 +
                      p.payload.mass * link.length * link.length + p.payload.inertia;
    const double expected =
        std::sqrt(j.stiffness * (1.0 / (j.motorInertia * j.gearRatio * j.gearRatio) + 1.0 / Jl));
    Eigen::Matrix2d S;
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector2d unit = Eigen::Vector2d::Unit(k);
      S.col(k) = -forwardDynamics(arm, unit, Eigen::Vector2d::Zero(), Eigen::VectorXd::Zero(1));
    }
    const Eigen::Vector2cd eigen = S.eigenvalues();
    const double largest = std::max(eigen(0).real(), eigen(1).real());
    const double smallest = std::min(eigen(0).real(), eigen(1).real());
    INFO("omega " << std::sqrt(largest) << " rad/s, expected " << expected);
    CHECK(std::abs(std::sqrt(largest) - expected) <= 1e-10 * expected);
    CHECK(std::abs(smallest) <= 1e-10 * largest);  // the rigid-body mode
  }
}

TEST_CASE("elastic-joint forward dynamics solves M(x) x'' = F, and T = 1/2 xd^T M xd", "[joints]") {
  std::mt19937 rng(11);
  for (const ArmModel model : kModels) {
    for (const RotorCoupling coupling : kCouplings) {
      ArmParameters p = elasticPaperArm(model, coupling);
      p.gravity = {0.0, -9.81};
      p.damping.joint = {0.01, 0.02};
      for (auto& link : p.links) {
        link.joint->damping = 0.3;
        link.joint->friction = {1e-4, 2e-3, 0.05};
      }
      const ElasticArm arm(p);
      const DynamicArm& links = arm.linkArm();
      const int n = arm.links(), N = arm.linkCoordinates();
      INFO(modelName(model) << (coupling == RotorCoupling::Complete ? ", complete" : ", reduced"));
      for (int trial = 0; trial < 5; ++trial) {
        Eigen::VectorXd x, xd;
        randomState(rng, arm, x, xd);
        const Eigen::VectorXd u = randomVector(rng, n, 0.3);
        // F from the definitions, term by term
        const Eigen::VectorXd q = x.head(N), qd = xd.head(N);
        const Eigen::VectorXd twist =
            (x.tail(n).array() / arm.gearRatio().array() - q.head(n).array()).matrix();
        const Eigen::VectorXd slip =
            (xd.tail(n).array() / arm.gearRatio().array() - qd.head(n).array()).matrix();
        const Eigen::VectorXd tau =
            arm.jointStiffness().cwiseProduct(twist) + arm.jointDamping().cwiseProduct(slip);
        Eigen::VectorXd friction(n);
        for (int i = 0; i < n; ++i) {
          const double w = xd(N + i);
          friction(i) =
              p.links[static_cast<std::size_t>(i)].joint->friction.viscous * w +
              p.links[static_cast<std::size_t>(i)].joint->friction.coulomb *
                  std::tanh(w / p.links[static_cast<std::size_t>(i)].joint->friction.smoothing);
        }
        Eigen::VectorXd F(N + n);
        F.head(N) = -bias(links, q, qd) - generalizedGravity(links, q) -
                    links.stiffness().cwiseProduct(q) - links.dampingDiagonal().cwiseProduct(qd);
        F.head(n) += tau;
        F.tail(n) = u - (tau.array() / arm.gearRatio().array()).matrix() - friction;
        const Eigen::MatrixXd M = inertia(arm, x);
        const Eigen::VectorXd expected = M.ldlt().solve(F);
        const Eigen::VectorXd xdd = forwardDynamics(arm, x, xd, u);
        CHECK((xdd - expected).norm() <= 1e-9 * expected.norm());
        CHECK(kineticEnergy(arm, x, xd) == Approx(0.5 * xd.dot(M * xd)).epsilon(1e-12));
        // the reduced model drops exactly the cross term
        if (coupling == RotorCoupling::Reduced) CHECK(M.topRightCorner(N, n).isZero(0.0));
      }
    }
  }
}

TEST_CASE("stiff elastic joints converge to the rigid joint with the rotor in the hub, like 1/k",
          "[joints][cvode]") {
  // One flexible link (the paper's, two modes) on joint 1: its rotor sits on the ground, so as
  // k grows the run tends to the rigid-joint arm with r^2 J_m added to the hub inertia and the
  // joint torque r u (the existing model, unchanged). The spring's twist tau / k makes the
  // difference fall like 1/k.
  ArmParameters rigid = deLucaSiciliano1991Arm();
  rigid.links.resize(1);
  const double r = 50.0, Jm = 2e-5;
  rigid.links[0].hubInertia += r * r * Jm;
  const DynamicArm reference(rigid);
  const auto torque = [](double t) { return 0.2 * std::sin(6.0 * t); };
  CvodeOptions c;
  c.relativeTolerance = 1e-11;
  c.absoluteTolerance = 1e-13;
  c.duration = 1.0;
  c.outputStep = 0.01;
  Trajectory<DynamicArm> expected;
  Eigen::VectorXd ur(1);
  simulateCvode(
      reference, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3),
      [&](double t, const auto&, const auto&) -> const Eigen::VectorXd& {
        ur(0) = r * torque(t);
        return ur;
      },
      c, expected);
  std::vector<double> stiffness, error;
  for (const double k : {1e3, 1e4, 1e5, 1e6}) {
    ArmParameters p = deLucaSiciliano1991Arm();
    p.links.resize(1);
    JointParameters j;
    j.stiffness = k;
    j.motorInertia = Jm;
    j.gearRatio = r;
    p.links[0].joint = j;
    const ElasticArm arm(p);
    Trajectory<ElasticArm> run;
    Eigen::VectorXd u(1);
    simulateCvode(
        arm, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4),
        [&](double t, const auto&, const auto&) -> const Eigen::VectorXd& {
          u(0) = torque(t);
          return u;
        },
        c, run);
    REQUIRE(run.size() == expected.size());
    double worst = 0.0;
    for (std::size_t s = 0; s < run.size(); ++s)
      worst = std::max(worst, (run.q[s].head(3) - expected.q[s]).cwiseAbs().maxCoeff());
    stiffness.push_back(std::log(k));
    error.push_back(std::log(worst));
    WARN("k = " << k << " N m/rad: max |q - q_rigid| = " << worst);
  }
  // least-squares slope of log error against log k
  const double meanK = (stiffness[0] + stiffness[1] + stiffness[2] + stiffness[3]) / 4.0;
  const double meanE = (error[0] + error[1] + error[2] + error[3]) / 4.0;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    sxy += (stiffness[i] - meanK) * (error[i] - meanE);
    sxx += (stiffness[i] - meanK) * (stiffness[i] - meanK);
  }
  const double slope = sxy / sxx;
  WARN("fitted slope " << slope);
  CHECK(slope == Approx(-1.0).margin(0.1));
}

TEST_CASE(
    "undamped elastic-joint arms conserve energy; damping and friction lose what they dissipate",
    "[joints][cvode][energy]") {
  for (const ArmModel model : kModels) {
    for (const RotorCoupling coupling : kCouplings) {
      INFO(modelName(model) << (coupling == RotorCoupling::Complete ? ", complete" : ", reduced"));
      // free, undamped, frictionless: E constant
      const ElasticArm arm(elasticPaperArm(model, coupling));
      Eigen::VectorXd x0 = Eigen::VectorXd::Zero(8), xd0 = Eigen::VectorXd::Zero(8);
      // the links bent, each spring twisted by 0.002 rad (0.1 N m)
      x0 << 0.0, 0.5, 0.02, 0.001, 0.03, 0.0005, 0.1, 25.1;
      CvodeOptions c;  // (Adams: a smooth, non-stiff run)
      c.method = CvodeOptions::Method::Adams;
      c.relativeTolerance = 1e-10;
      c.absoluteTolerance = 1e-12;
      c.duration = 1.0;
      c.outputStep = 0.01;
      Trajectory<ElasticArm> free;
      simulateCvode(arm, x0, xd0, ZeroTorque<Eigen::Dynamic>{2}, c, free);
      WARN(modelName(model) << ": relative energy drift " << free.relativeEnergyDrift());
      CHECK(free.relativeEnergyDrift() < 1e-8);

      // damped joints and links, friction, a motor torque: E(t) - E(0) = int (u . w - P) dt
      const ElasticArm lossy(lossyElasticArm(model, coupling, 0.01));
      Eigen::VectorXd u(2);
      const auto input = [&](double t, const auto&, const auto&) -> const Eigen::VectorXd& {
        u << 0.004 * std::sin(5.0 * t), -0.003 * std::cos(3.0 * t);
        return u;
      };
      c.outputStep = 1e-4;  // (Simpson's rule below: error ~ (h omega)^4 / 180 of the power)
      Trajectory<ElasticArm> run;
      simulateCvode(lossy, x0, xd0, input, c, run);
      // Simpson's rule over the samples: the input's power u . theta_m' and the dissipation
      const auto simpson = [&](const auto& f) {
        double sum = 0.0;
        for (std::size_t s = 0; s + 2 < run.size(); s += 2)
          sum += (1e-4 / 3.0) * (f(s) + 4.0 * f(s + 1) + f(s + 2));
        return sum;
      };
      REQUIRE(run.size() % 2 == 1);
      const double supplied =
          simpson([&](std::size_t s) { return run.u[s].dot(run.qd[s].tail(2)); });
      const double dissipated =
          simpson([&](std::size_t s) { return dissipatedPower(lossy, run.q[s], run.qd[s]); });
      const double change = run.energy.back() - run.energy.front();
      INFO("E(1) - E(0) = " << change << " J; supplied " << supplied << " J, dissipated "
                            << dissipated << " J");
      CHECK(dissipated > 0.0);
      CHECK(std::abs(change - (supplied - dissipated)) <= 1e-6 * dissipated);
    }
  }
}

TEST_CASE("elastic joints: every joint elastic, values validated by name", "[joints]") {
  ArmParameters p = elasticPaperArm();
  p.links[1].joint.reset();
  CHECK_THROWS_WITH(ElasticArm(p), Catch::Contains("links[1].joint: missing"));
  p = elasticPaperArm();
  p.links[0].joint->stiffness = 0.0;
  CHECK_THROWS_WITH(ElasticArm(p), Catch::Contains("links[0].joint.stiffness"));
  p = elasticPaperArm();
  p.links[1].joint->friction.smoothing = -1.0;
  CHECK_THROWS_WITH(ElasticArm(p), Catch::Contains("links[1].joint.friction.smoothing"));
  p = elasticPaperArm();
  p.links[1].joint->motorInertia = std::nan("");
  CHECK_THROWS_WITH(ElasticArm(p), Catch::Contains("links[1].joint.motor_inertia"));
  // a plain Arm keeps its rigid joints, bit for bit
  const DynamicArm withJoints(elasticPaperArm()), without(deLucaSiciliano1991Arm());
  const Eigen::VectorXd q = Eigen::VectorXd::Constant(6, 0.01),
                        qd = Eigen::VectorXd::Constant(6, 0.3);
  CHECK((forwardDynamics(withJoints, q, qd, Eigen::Vector2d(0.1, -0.2)) -
         forwardDynamics(without, q, qd, Eigen::Vector2d(0.1, -0.2)))
            .isZero(0.0));
}

TEST_CASE("elastic joints on a fixed-size arm: noexcept, and the same as on run-time sizes",
          "[joints][realtime]") {
  using Fixed = ElasticJointArm<Arm<2, 2>>;
  const Fixed fixed(elasticPaperArm());
  const ElasticArm dynamic(elasticPaperArm());
  ArmData<Fixed> data(fixed);
  std::mt19937 rng(5);
  Eigen::VectorXd x, xd;
  randomState(rng, dynamic, x, xd);
  const Fixed::Vector xf = x, xdf = xd;
  const Eigen::Vector2d u(0.1, -0.05);
  static_assert(noexcept(forwardDynamics(fixed, data, xf, xdf, u)));
  static_assert(Fixed::Traits::coordinates == 8);
  REQUIRE(forwardDynamics(fixed, data, xf, xdf, u));
  const Eigen::VectorXd expected = forwardDynamics(dynamic, x, xd, Eigen::VectorXd(u));
  CHECK((data.qdd - expected).norm() <= 1e-12 * expected.norm());
}

namespace {

/// The exact frequency equation of one flexible link on an elastic joint, about theta = 0 in
/// the horizontal plane. With v(x, t) = x theta + w the absolute transverse displacement
/// (v(0) = 0, v'(0) = theta), EI v'''' + rho v'' = 0, and at the tip the payload:
/// EI v'''(l) + w^2 M_p v(l) = 0, EI v''(l) - w^2 J_p v'(l) = 0. The hub: EI v''(0) = Z theta,
/// Z = k - w^2 J_h with the motor clamped; with it free (J_r = r^2 J_m, the gear output
/// phi = k theta / (k - w^2 J_r)) Z = -w^2 (J_h + J_r k / (k - w^2 J_r)), whose pole the
/// factor (k - w^2 J_r) on that row removes. v = a (cos bx - cosh bx) + b sin bx + c sinh bx,
/// w^2 = EI b^4 / rho: the determinant of the three conditions on (a, b, c).
double jointBeamDeterminant(double omega, const LinkParameters& link, const Payload& payload,
                            bool motorClamped) {
  const JointParameters& j = *link.joint;
  const double EI = link.rigidity, l = link.length, w2 = omega * omega;
  const double beta = std::pow(w2 * link.density / EI, 0.25), bl = beta * l;
  const double s = std::sin(bl), c = std::cos(bl), sh = std::sinh(bl), ch = std::cosh(bl);
  const double Jr = j.gearRatio * j.gearRatio * j.motorInertia, k = j.stiffness;
  Eigen::Matrix3d D;
  if (motorClamped) {  // -2 EI b^2 a - Z b (b + c) = 0
    const double Z = k - w2 * link.hubInertia;
    D.row(0) << -2.0 * EI * beta * beta, -Z * beta, -Z * beta;
  } else {  // (times k - w^2 J_r)
    const double Zp = -w2 * (link.hubInertia * (k - w2 * Jr) + Jr * k);
    D.row(0) << -2.0 * EI * beta * beta * (k - w2 * Jr), -Zp * beta, -Zp * beta;
  }
  const double b2 = beta * beta, b3 = b2 * beta;
  D.row(1) << EI * b3 * (s - sh) + w2 * payload.mass * (c - ch),
      -EI * b3 * c + w2 * payload.mass * s, EI * b3 * ch + w2 * payload.mass * sh;
  D.row(2) << EI * b2 * (-c - ch) - w2 * payload.inertia * beta * (-s - sh),
      -EI * b2 * s - w2 * payload.inertia * beta * c,
      EI * b2 * sh - w2 * payload.inertia * beta * ch;
  return D.determinant();
}

}  // namespace

TEST_CASE("a flexible link on an elastic joint: the exact frequency equation", "[joints][modes]") {
  // the paper's link 1 with its payload, on a harmonic-drive-like joint (the gear's resonance
  // near the link's first mode): armModes with the motor free and clamped, against the roots of
  // the determinant above, for the three link models (linearised about the straight arm they
  // agree) and more modes
  ArmParameters p = deLucaSiciliano1991Arm();
  p.links.resize(1);
  JointParameters j;
  j.stiffness = 50.0;
  j.motorInertia = 2e-5;
  j.gearRatio = 50.0;
  p.links[0].joint = j;
  for (const bool clamped : {false, true}) {
    for (const ArmModel model : kModels) {
      double previousError = 1.0;
      for (const int modes : {4, 8, 12}) {
        p.model = model;
        p.links[0].modes = modes;
        const ElasticArm arm(p);
        const ArmModes m = armModes(arm, Eigen::VectorXd::Zero(arm.coordinates()), clamped);
        const int first = clamped ? 0 : 1;  // (free: the rigid-body mode at 0)
        if (!clamped) CHECK(m.frequencyHz(0) == 0.0);
        double worst = 0.0;
        for (int k = first; k < first + 3; ++k) {
          const double omega = 2.0 * M_PI * m.frequencyHz(k);
          const auto f = [&](double w) {
            return jointBeamDeterminant(w, p.links[0], p.payload, clamped);
          };
          // the root next to the assembled frequency (which lies above it: Rayleigh-Ritz)
          double low = omega * (1.0 - 1e-3), high = omega * (1.0 + 1e-6);
          REQUIRE(f(low) * f(high) < 0.0);
          boost::uintmax_t iterations = 200;
          const auto root = boost::math::tools::toms748_solve(
              f, low, high, boost::math::tools::eps_tolerance<double>(52), iterations);
          const double exact = 0.5 * (root.first + root.second);
          worst = std::max(worst, (omega - exact) / exact);
          CHECK(omega >= exact * (1.0 - 1e-10));  // (to the roots' precision)
        }
        WARN(modelName(model) << (clamped ? ", motor clamped" : ", motor free") << ", " << modes
                              << " modes: worst relative error of the first three " << worst);
        CHECK(worst < previousError);
        previousError = worst;
        if (modes == 12) CHECK(worst <= 1e-8);
      }
    }
  }
}

TEST_CASE("elastic-joint linearisation equals finite differences at a held posture under gravity",
          "[joints][linearization]") {
  for (const ArmModel model : kModels) {
    ArmParameters p = lossyElasticArm(model, RotorCoupling::Complete, 0.0);
    p.gravity = {0.0, -9.81};
    for (auto& link : p.links) link.rigidity = 100.0;  // (EI = 1 would fold under gravity)
    const ElasticArm arm(p);
    const auto eq = holdingEquilibrium(arm, Eigen::Vector2d(0.4, -0.7));
    const int size = arm.coordinates();
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(size);
    // held: at rest under u, x'' = 0
    CHECK(forwardDynamics(arm, eq.q, zero, eq.u).cwiseAbs().maxCoeff() <= 1e-7);
    const auto lin = linearize(arm, eq.q, eq.u);
    Eigen::MatrixXd A(2 * size, 2 * size), Bu(2 * size, 2);
    A.setZero();
    A.topRightCorner(size, size).setIdentity();
    Bu.setZero();
    const double h = 1e-6;
    for (int k = 0; k < size; ++k) {
      const Eigen::VectorXd e = h * Eigen::VectorXd::Unit(size, k);
      A.block(size, k, size, 1) = (forwardDynamics(arm, eq.q + e, zero, eq.u) -
                                   forwardDynamics(arm, eq.q - e, zero, eq.u)) /
                                  (2 * h);
      A.block(size, size + k, size, 1) =
          (forwardDynamics(arm, eq.q, e, eq.u) - forwardDynamics(arm, eq.q, -e, eq.u)) / (2 * h);
    }
    for (int i = 0; i < 2; ++i) {
      const Eigen::VectorXd e = h * Eigen::VectorXd::Unit(2, i);
      Bu.block(size, i, size, 1) = (forwardDynamics(arm, eq.q, zero, eq.u + e) -
                                    forwardDynamics(arm, eq.q, zero, eq.u - e)) /
                                   (2 * h);
    }
    INFO(modelName(model));
    CHECK((lin.A - A).cwiseAbs().maxCoeff() <= 1e-6 * A.cwiseAbs().maxCoeff());
    CHECK((lin.Bu - Bu).cwiseAbs().maxCoeff() <= 1e-6 * Bu.cwiseAbs().maxCoeff());
    // not an equilibrium: named
    Eigen::VectorXd off = eq.q;
    off(arm.linkCoordinates()) += 0.1;
    CHECK_THROWS_WITH(linearize(arm, off, eq.u), Catch::Contains("not an equilibrium"));
  }
}

TEST_CASE("motor-side PD on elastic joints: regulation, and gravity compensation at the motors",
          "[joints][control][cvode]") {
  // The usual practice (Tomei 1991; De Luca, Siciliano and Zollo 2005 for flexible links): PD
  // on the motor angles, u = (kp (theta_d - theta_m / r) - kd theta_m' / r) / r, plus in a
  // vertical plane the constant motor torques u_g and angles theta_m,d of the posture held at
  // theta_d (holdingEquilibrium), which makes that posture the closed loop's equilibrium.
  const Eigen::Vector2d target(0.6, -0.4);
  const Eigen::Vector2d kp(60.0, 20.0), kd(6.0, 2.0);  // [N m/rad], [N m s/rad] at the joints
  CvodeOptions c;
  c.relativeTolerance = 1e-9;
  c.absoluteTolerance = 1e-11;
  c.duration = 20.0;
  c.outputStep = 0.01;
  for (const bool vertical : {false, true}) {
    ArmParameters p = elasticPaperArm();
    // stiffer links than the paper's (EI = 1 N m^2 folds under gravity and under these gains)
    for (auto& link : p.links) link.rigidity = 100.0;
    if (vertical) p.gravity = {0.0, -9.81};
    p.damping.structural = Damping::Structural::SqrtStiffness;
    const ElasticArm arm(p);
    const auto held = holdingEquilibrium(arm, target);
    const Eigen::Vector2d r = arm.gearRatio();
    for (const bool compensate : {false, true}) {
      const Eigen::Vector2d ug = compensate ? Eigen::Vector2d(held.u) : Eigen::Vector2d::Zero();
      const Eigen::Vector2d goal =  // the gear outputs' targets theta_m,d / r
          compensate ? Eigen::Vector2d(held.q.tail(2).cwiseQuotient(r)) : target;
      Eigen::VectorXd u(2);
      const auto pd = [&](double, const auto& x, const auto& xd) -> const Eigen::VectorXd& {
        const Eigen::Vector2d output = x.tail(2).cwiseQuotient(r),
                              rate = xd.tail(2).cwiseQuotient(r);
        u = ug + (kp.cwiseProduct(goal - output) - kd.cwiseProduct(rate)).cwiseQuotient(r);
        return u;
      };
      Trajectory<ElasticArm> run;
      simulateCvode(arm, Eigen::VectorXd::Zero(8), Eigen::VectorXd::Zero(8), pd, c, run);
      const double error = (run.q.back().head(2) - target).cwiseAbs().maxCoeff();
      const double rates = run.qd.back().head(2).cwiseAbs().maxCoeff();  // theta'
      WARN((vertical ? "vertical" : "horizontal")
           << (compensate ? ", PD + gravity" : ", PD") << ": |theta(20) - theta_d| = " << error
           << " rad, |theta'(20)| = " << rates);
      CHECK(rates <= 1e-2);  // (a lightly damped link mode near 200 rad/s rings on)
      if (!vertical || compensate) {
        CHECK(error <= 1e-4);  // the posture reached
        CHECK((run.q.back() - held.q).cwiseAbs().maxCoeff() <=
              1e-3 * held.q.cwiseAbs().maxCoeff() + 1e-4);
      } else {
        CHECK(error >= 0.05);  // gravity pulls a plain PD off the target
      }
    }
  }
}

TEST_CASE("elastic-joint inverse dynamics and forward-dynamics derivatives",
          "[joints][derivatives]") {
  // inverse dynamics at forward dynamics' x'' gives (0, u); the derivatives equal central
  // differences of forward dynamics, for the three models and both couplings, with joint
  // damping, friction and gravity
  std::mt19937 rng(11);
  for (const ArmModel model : kModels) {
    for (const RotorCoupling coupling : kCouplings) {
      INFO(modelName(model) << (coupling == RotorCoupling::Complete ? ", complete" : ", reduced"));
      ArmParameters p = lossyElasticArm(model, coupling, 0.0);
      p.gravity = {0.0, -9.81};
      for (auto& link : p.links) link.rigidity = 100.0;
      const ElasticArm arm(p);
      Eigen::VectorXd x, xd;
      randomState(rng, arm, x, xd);
      const Eigen::VectorXd u = randomVector(rng, 2, 0.01);
      const Eigen::VectorXd xdd = forwardDynamics(arm, x, xd, u);
      const Eigen::VectorXd F = inverseDynamics(arm, x, xd, xdd);
      Eigen::VectorXd expected = Eigen::VectorXd::Zero(8);
      expected.tail(2) = u;
      CHECK((F - expected).cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + xdd.cwiseAbs().maxCoeff()));

      ForwardDynamicsDerivatives<ElasticArm> d;
      REQUIRE(forwardDynamicsDerivatives(arm, x, xd, u, d));
      CHECK((d.qdd - xdd).cwiseAbs().maxCoeff() <= 1e-12 * xdd.cwiseAbs().maxCoeff());
      const double h = 1e-6;
      for (int k = 0; k < 8; ++k) {
        const Eigen::VectorXd e = h * Eigen::VectorXd::Unit(8, k);
        const Eigen::VectorXd dx =
            (forwardDynamics(arm, x + e, xd, u) - forwardDynamics(arm, x - e, xd, u)) / (2 * h);
        const Eigen::VectorXd dv =
            (forwardDynamics(arm, x, xd + e, u) - forwardDynamics(arm, x, xd - e, u)) / (2 * h);
        INFO("coordinate " << k);
        CHECK((d.dqddDq.col(k) - dx).cwiseAbs().maxCoeff() <=
              1e-6 * (1.0 + d.dqddDq.cwiseAbs().maxCoeff()));
        CHECK((d.dqddDqd.col(k) - dv).cwiseAbs().maxCoeff() <=
              1e-6 * (1.0 + d.dqddDqd.cwiseAbs().maxCoeff()));
      }
      for (int i = 0; i < 2; ++i) {
        const Eigen::VectorXd e = 1e-4 * Eigen::VectorXd::Unit(2, i);  // (x'' is linear in u)
        const Eigen::VectorXd du =
            (forwardDynamics(arm, x, xd, u + e) - forwardDynamics(arm, x, xd, u - e)) / 2e-4;
        CHECK((d.dqddDu.col(i) - du).cwiseAbs().maxCoeff() <=
              1e-8 * d.dqddDu.cwiseAbs().maxCoeff());
      }
    }
  }
}

TEST_CASE("elastic-joint regressor: Y pi equals the inverse dynamics", "[joints][regressor]") {
  // first-order links (the link regressor's model) with gravity, link and joint damping and
  // friction, both couplings, random states and accelerations
  std::mt19937 rng(13);
  for (const RotorCoupling coupling : kCouplings) {
    ArmParameters p = lossyElasticArm(ArmModel::FirstOrder, coupling, 0.1);
    p.gravity = {0.0, -9.81};
    const ElasticArm arm(p);
    const auto layout = regressorLayout(arm);
    const Eigen::VectorXd pi = regressorParameters(arm);
    REQUIRE(static_cast<Eigen::Index>(layout.size()) == pi.size());
    CHECK(layout.back().description == "friction coulomb of joint 2");
    Eigen::MatrixXd Y(8, pi.size());
    for (int trial = 0; trial < 5; ++trial) {
      Eigen::VectorXd x, xd;
      randomState(rng, arm, x, xd);
      const Eigen::VectorXd xdd = randomVector(rng, 8, 2.0);
      regressor(arm, x, xd, xdd, Y);
      const Eigen::VectorXd F = inverseDynamics(arm, x, xd, xdd);
      INFO("trial " << trial);
      CHECK((Y * pi - F).cwiseAbs().maxCoeff() <= 1e-11 * (1.0 + F.cwiseAbs().maxCoeff()));
    }
  }
}
