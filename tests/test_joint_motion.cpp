// Joint-space inverse dynamics and prescribed joint motion, both models: the torques it returns
// give back the requested joint accelerations in forward dynamics, the work they do equals the
// change of energy, and the spin-up beam of Kane, Ryan and Banerjee (1987) converges in the
// number of modes.
#include <catch2/catch.hpp>
#include <random>

#include "flexlink/simulate/joint_motion.hpp"
#include "support.hpp"
#ifdef FLEXLINK_TEST_CVODE
#include "flexlink/simulate/joint_motion_cvode.hpp"
#endif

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

TEST_CASE("spin-up beam (Kane, Ryan and Banerjee 1987): the models, converged in the modes",
          "[joint_motion][nonlinear]") {
  // 10 m, rho A = 1.2 kg/m, EI = 14000 N m^2, spun up to 6 rad/s in 15 s, then 15 s at 6 rad/s.
  std::vector<double> peak;
  std::vector<Eigen::VectorXd> converged;  // each model's tip history with 6 modes
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear, ArmModel::GeometricallyExact}) {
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
    converged.push_back(tips[1]);
  }
  // the centrifugal stiffening reduces the lag (first-order 0.569 m, nonlinear 0.545 m here)
  CHECK(peak[1] > peak[0] + 0.01);
  // the geometrically exact model carries the stiffening too: the nonlinear model's answer to
  // within its third-order kinematics (measured 2.2 mm over the run, peak lags 0.5712 and
  // 0.5734 m; as large as the distance reported between the nonlinear model and an independent
  // exact reference of this beam, docs/models.md)
  const double apart = (converged[2] - converged[1]).cwiseAbs().maxCoeff();
  INFO("geometrically exact and nonlinear tip deflections differ by " << apart << " m");
  CHECK(apart < 3e-3);
  CHECK(peak[2] > peak[0] + 0.01);
}

namespace {
/// The analytic rest-to-rest motion sampled into a table of `rows` rows over [0, T].
JointMotion<Eigen::Dynamic> sampledTable(const JointMotion<Eigen::Dynamic>& motion, int rows) {
  const int n = motion.joints();
  std::vector<double> t(static_cast<std::size_t>(rows));
  Eigen::MatrixXd p(n, rows), v(n, rows), a(n, rows);
  for (int k = 0; k < rows; ++k) {
    t[static_cast<std::size_t>(k)] = motion.duration() * k / (rows - 1);
    const auto s = motion(t[static_cast<std::size_t>(k)]);
    p.col(k) = s.position;
    v.col(k) = s.velocity;
    a.col(k) = s.acceleration;
  }
  return JointMotion<Eigen::Dynamic>::table(t, p, v, a);
}
}  // namespace

TEST_CASE("a table of joint samples gives the analytic motion's run", "[joint_motion]") {
  const Eigen::Vector2d start(0.2, -0.1), amplitude(1.0, -0.5);
  const auto analytic = JointMotion<Eigen::Dynamic>::restToRest(start, amplitude, 1.0);
  const auto table = sampledTable(analytic, 101);
  CHECK(table.kind() == JointMotion<Eigen::Dynamic>::Kind::Table);
  CHECK(table.duration() == 1.0);
  // between the rows: quintic Hermite interpolation, error O(h^6) in theta, O(h^4) in theta''
  double worst[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k <= 1000; ++k) {
    const double t = 1e-3 * k + 3.3e-4 * (k % 3 == 1);
    const auto a = analytic(t), b = table(t);
    worst[0] = std::max(worst[0], (a.position - b.position).cwiseAbs().maxCoeff());
    worst[1] = std::max(worst[1], (a.velocity - b.velocity).cwiseAbs().maxCoeff());
    worst[2] = std::max(worst[2], (a.acceleration - b.acceleration).cwiseAbs().maxCoeff());
  }
  INFO("worst errors " << worst[0] << " " << worst[1] << " " << worst[2]);
  CHECK(worst[0] < 1e-11);
  CHECK(worst[1] < 1e-9);
  CHECK(worst[2] < 1e-6);  // (theta'' peaks at 2 pi = 6.3 rad/s^2)
  // the whole run: deflections and torques as from the analytic motion
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear}) {
    const DynamicArm arm(withModel(deLucaSiciliano1991Arm(2), model));
    Rk4Options options;
    options.step = 1e-3;
    options.duration = 1.2;  // (past the table's end: held at its last row, here at rest)
    options.outputStep = 1e-2;
    Trajectory<DynamicArm> a, b;
    simulateJointMotion(arm, analytic, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4), options,
                        a);
    simulateJointMotion(arm, table, Eigen::VectorXd::Zero(4), Eigen::VectorXd::Zero(4), options, b);
    REQUIRE(a.size() == b.size());
    double du = 0.0, dq = 0.0, peak = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      du = std::max(du, (a.u[k] - b.u[k]).cwiseAbs().maxCoeff());
      dq = std::max(dq, (a.q[k] - b.q[k]).cwiseAbs().maxCoeff());
      peak = std::max(peak, a.u[k].cwiseAbs().maxCoeff());
    }
    INFO("model " << static_cast<int>(model) << ": torque " << du << " of " << peak
                  << ", coordinates " << dq);
    CHECK(du < 1e-6 * peak);
    CHECK(dq < 1e-9);
  }
}

TEST_CASE("a joint table names its first bad entry", "[joint_motion][errors]") {
  using M = JointMotion<Eigen::Dynamic>;
  const Eigen::MatrixXd p = Eigen::MatrixXd::Zero(2, 3);
  const auto message = [&](std::vector<double> t, Eigen::MatrixXd positions) {
    try {
      M::table(t, positions, Eigen::MatrixXd::Zero(positions.rows(), positions.cols()),
               Eigen::MatrixXd::Zero(positions.rows(), positions.cols()));
    } catch (const Error& e) {  // (InvalidParameter; DimensionMismatch for sizes)
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(message({0.0, 0.5, 0.5}, p),
             Catch::Contains("joint_motion.table[2].t") && Catch::Contains("increase"));
  CHECK_THAT(message({0.1, 0.5, 1.0}, p), Catch::Contains("first time must be 0"));
  CHECK_THAT(message({0.0}, Eigen::MatrixXd::Zero(2, 1)), Catch::Contains("at least 2 rows"));
  Eigen::MatrixXd bad = p;
  bad(1, 1) = std::nan("");
  CHECK_THAT(message({0.0, 0.5, 1.0}, bad), Catch::Contains("joint_motion.table[1].theta"));
  CHECK_THAT(message({0.0, 0.5}, p), Catch::Contains("joint_motion.table rows"));
}

#ifdef FLEXLINK_TEST_CVODE
TEST_CASE("prescribed joint motion under CVODE equals the RK4 run, both models",
          "[joint_motion][cvode]") {
  const Eigen::Vector2d start(0.2, -0.1), amplitude(1.0, -0.5);
  const auto motion = JointMotion<Eigen::Dynamic>::restToRest(start, amplitude, 1.0);
  for (ArmModel model : {ArmModel::FirstOrder, ArmModel::Nonlinear}) {
    const DynamicArm arm(withModel(deLucaSiciliano1991Arm(2), model));
    Eigen::VectorXd delta0 = Eigen::VectorXd::Zero(4);
    delta0(0) = 0.01;  // (a deflected start, so that the deflections' own dynamics show)
    Rk4Options rk4;
    rk4.step = 2.5e-4;
    rk4.duration = 1.5;
    rk4.outputStep = 1e-2;
    CvodeOptions cvode;
    cvode.relativeTolerance = 1e-10;
    cvode.absoluteTolerance = 1e-12;
    cvode.duration = 1.5;
    cvode.outputStep = 1e-2;
    Trajectory<DynamicArm> a, b;
    simulateJointMotion(arm, motion, delta0, Eigen::VectorXd::Zero(4), rk4, a);
    simulateJointMotionCvode(arm, motion, delta0, Eigen::VectorXd::Zero(4), cvode, b);
    REQUIRE(a.size() == b.size());
    double dq = 0.0, du = 0.0, peak = 0.0, deflection = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      CHECK(b.time[k] == Approx(a.time[k]).margin(1e-12));
      // the joints exactly where the motion puts them
      CHECK((b.q[k].head(2) - motion(b.time[k]).position).cwiseAbs().maxCoeff() == 0.0);
      dq = std::max(dq, (a.q[k] - b.q[k]).cwiseAbs().maxCoeff());
      du = std::max(du, (a.u[k] - b.u[k]).cwiseAbs().maxCoeff());
      peak = std::max(peak, a.u[k].cwiseAbs().maxCoeff());
      deflection = std::max(deflection, a.q[k].tail(4).cwiseAbs().maxCoeff());
    }
    INFO("model " << static_cast<int>(model) << ": deflections " << dq << " of " << deflection
                  << ", torques " << du << " of " << peak);
    CHECK(dq < 1e-7 * deflection);
    CHECK(du < 1e-6 * peak);
  }
}
#endif
