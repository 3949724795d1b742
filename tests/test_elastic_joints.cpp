// Elastic joints and motors (flexlink/joints/): the two-inertia frequency of a rigid link on an
// elastic joint, forward dynamics against the block solve of M(x) x'' = F, the kinetic energy
// against 1/2 xd^T M xd, the rigid limit (the rotor's inertia reflected into the hub) with its
// error falling like 1/k, energy conservation and the power balance under CVODE, for the three
// link models and both rotor couplings.
#include <Eigen/Eigenvalues>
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
      ArmParameters p = elasticPaperArm(model, coupling);
      p.damping.structural = Damping::Structural::SqrtStiffness;
      p.damping.value = 0.01;
      for (auto& link : p.links) {
        link.joint->damping = 0.05;
        link.joint->friction = {2e-5, 1e-3, 0.5};
      }
      const ElasticArm lossy(p);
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
