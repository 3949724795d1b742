// Joint-space inverse dynamics and prescribed joint motion, both models: the torques it returns
// give back the requested joint accelerations in forward dynamics, the work they do equals the
// change of energy, and the spin-up beam of Kane, Ryan and Banerjee (1987) converges in the
// number of modes.
#include <catch2/catch.hpp>
#include <random>

#include "flexlink/simulate/joint_motion.hpp"
#include "support.hpp"

using namespace flexlink;
using test::relativeError;

namespace {
ArmParameters withModel(ArmParameters p, ArmModel model) {
  p.model = model;
  return p;
}
}  // namespace

TEST_CASE("joint-space inverse dynamics inverts forward dynamics, both models", "[joint_motion]") {
  std::mt19937 rng(21);
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear}) {
    for (const std::vector<int>& modes : {std::vector<int>{2, 2}, {3}, {1, 0, 2}}) {
      ArmParameters p = withModel(test::randomArm(rng, modes), model);
      p.gravity = {0.3, -9.81};
      p.damping = {std::vector<double>(modes.size(), 0.05), Damping::Structural::ModalRatio, 0.02};
      const DynamicArm arm(p);
      const int n = arm.links(), N = arm.coordinates();
      for (int trial = 0; trial < 5; ++trial) {
        const Eigen::VectorXd q = test::randomCoordinates<Eigen::VectorXd>(rng, n, N, 0.02);
        const Eigen::VectorXd qd = test::randomCoordinates<Eigen::VectorXd>(rng, n, N, 0.5);
        const Eigen::VectorXd thetaDDot = test::randomCoordinates<Eigen::VectorXd>(rng, n, n, 1.0);
        const auto id = jointSpaceInverseDynamics(arm, q, qd, thetaDDot);
        REQUIRE(id.positiveDefinite);
        CHECK(id.acceleration.head(n) == thetaDDot);
        const Eigen::VectorXd qdd = forwardDynamics(arm, q, qd, id.torque);
        CHECK(relativeError(qdd, id.acceleration) < 1e-10);
        // and the full inverse dynamics has zero deflection forces at that acceleration
        const Eigen::VectorXd tau = inverseDynamics(arm, q, qd, id.acceleration);
        CHECK(relativeError(Eigen::VectorXd(tau.head(n)), Eigen::VectorXd(id.torque)) < 1e-12);
        CHECK(tau.tail(N - n).cwiseAbs().maxCoeff() < 1e-10 * tau.cwiseAbs().maxCoeff());
      }
    }
  }
  // fixed size: the same numbers
  const Arm<2, 2> fixed(deLucaSiciliano1991Arm());
  const DynamicArm dynamic(deLucaSiciliano1991Arm());
  const Arm<2, 2>::Vector q = Arm<2, 2>::Vector::Constant(0.03),
                          qd = Arm<2, 2>::Vector::Constant(0.4);
  const auto a = jointSpaceInverseDynamics(fixed, q, qd, Eigen::Vector2d(0.5, -1.0));
  const auto b = jointSpaceInverseDynamics(dynamic, Eigen::VectorXd(q), Eigen::VectorXd(qd),
                                           Eigen::Vector2d(0.5, -1.0));
  CHECK(relativeError(a.torque, b.torque) < 1e-13);
}

TEST_CASE("prescribed joint motion: the joints follow it, the torques' work is the energy change",
          "[joint_motion]") {
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear}) {
    const DynamicArm arm(withModel(deLucaSiciliano1991Arm(2), model));
    const Eigen::Vector2d start(0.2, -0.1), amplitude(1.0, -0.5);
    const auto motion = JointMotion<Eigen::Dynamic>::restToRest(start, amplitude, 1.0);
    Rk4Options options;
    options.step = 2.5e-4;
    options.duration = 1.5;
    options.outputStep = 2.5e-4;
    Trajectory<DynamicArm> out;
    simulateJointMotion(arm, motion, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4), options,
                        out);
    REQUIRE(out.time.back() == Approx(1.5));
    CHECK(relativeError(Eigen::Vector2d(out.q.back().head(2)), Eigen::Vector2d(start + amplitude)) <
          1e-14);
    CHECK(out.qd.back().head(2).cwiseAbs().maxCoeff() == 0.0);
    // work of the joint torques (trapezoid) = E(t1) - E(t0), undamped
    double work = 0.0, peak = 0.0;
    for (std::size_t k = 1; k < out.size(); ++k) {
      const double dt = out.time[k] - out.time[k - 1];
      work +=
          0.5 * dt * (out.u[k].dot(out.qd[k].head(2)) + out.u[k - 1].dot(out.qd[k - 1].head(2)));
      peak = std::max(peak, out.u[k].cwiseAbs().maxCoeff());
    }
    const double change = out.energy.back() - out.energy.front();
    INFO("model " << static_cast<int>(model) << ": work " << work << ", energy change " << change);
    CHECK(peak > 0.1);
    CHECK(std::abs(work - change) < 1e-5 * std::abs(change));
  }
}

TEST_CASE("spin-up beam (Kane, Ryan and Banerjee 1987): both models, converged in the modes",
          "[joint_motion][nonlinear]") {
  // 10 m, rho A = 1.2 kg/m, EI = 14000 N m^2, spun up to 6 rad/s in 15 s, then 15 s at 6 rad/s.
  std::vector<double> peak;
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear}) {
    std::vector<Eigen::VectorXd> tips;
    for (int modes : {4, 6}) {
      ArmParameters p;
      LinkParameters link;
      link.length = 10.0;
      link.density = 1.2;
      link.rigidity = 14000.0;
      link.hubMass = 1.0;
      link.hubInertia = 1.0;
      link.modes = modes;
      p.links = {link};
      p.model = model;
      const DynamicArm arm(p);
      const auto motion = JointMotion<Eigen::Dynamic>::spinUp(
          Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 6.0), 15.0);
      Rk4Options options;
      options.step = 1e-3;
      options.duration = 30.0;
      options.outputStep = 0.5;
      Trajectory<DynamicArm> out;
      simulateJointMotion(arm, motion, Eigen::VectorXd::Zero(modes), Eigen::VectorXd::Zero(modes),
                          options, out);
      REQUIRE(out.time.back() == Approx(30.0));
      Eigen::VectorXd tip(static_cast<Eigen::Index>(out.size()));
      for (std::size_t k = 0; k < out.size(); ++k)
        tip(static_cast<Eigen::Index>(k)) = out.tipDeflection[k](0);
      tips.push_back(tip);
      CHECK(out.q.back()(0) == Approx(6.0 * (30.0 - 7.5)).epsilon(1e-12));
    }
    INFO("model " << static_cast<int>(model) << ": peak tip deflection " << tips[1].minCoeff()
                  << " m, 4 -> 6 modes differ by " << (tips[1] - tips[0]).cwiseAbs().maxCoeff());
    CHECK((tips[1] - tips[0]).cwiseAbs().maxCoeff() < 1e-3);
    CHECK(tips[1].minCoeff() < -0.5);  // the beam lags the hub by about half a metre
    peak.push_back(tips[1].minCoeff());
  }
  // the centrifugal stiffening reduces the lag (first-order 0.569 m, nonlinear 0.545 m here)
  CHECK(peak[1] > peak[0] + 0.01);
}
