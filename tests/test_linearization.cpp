// Linearisation about an equilibrium and arm-level natural modes.
#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>

#include "flexlink/arm/linearization.hpp"
#include "support.hpp"

using namespace flexlink;

TEST_CASE("linearisation equals finite differences of the forward dynamics", "[linearization]") {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.damping = Damping{{0.01, 0.02}, Damping::Structural::SqrtStiffness, 0.1};
  const Arm<2, 2> arm(p);
  using V = Arm<2, 2>::Vector;
  V q0 = V::Zero();
  q0 << 0.3, 1.1, 0, 0, 0, 0;
  const auto lin = linearize(arm, q0);
  Eigen::Matrix<double, 12, 12> A;
  Eigen::Matrix<double, 12, 2> Bu;
  const double h = 1e-6;
  for (int k = 0; k < 12; ++k) {
    V qp = q0, qm = q0, vp = V::Zero(), vm = V::Zero();
    (k < 6 ? qp(k) : vp(k - 6)) += h;
    (k < 6 ? qm(k) : vm(k - 6)) -= h;
    A.col(k) << (vp - vm) / (2 * h), (forwardDynamics(arm, qp, vp, Eigen::Vector2d::Zero()) -
                                      forwardDynamics(arm, qm, vm, Eigen::Vector2d::Zero())) /
                                         (2 * h);
  }
  for (int k = 0; k < 2; ++k) {
    Eigen::Vector2d up = Eigen::Vector2d::Zero(), um = up;
    up(k) += h;
    um(k) -= h;
    Bu.col(k) << V::Zero(),
        (forwardDynamics(arm, q0, V::Zero(), up) - forwardDynamics(arm, q0, V::Zero(), um)) /
            (2 * h);
  }
  CHECK(test::relativeError(lin.A, A) < 1e-7);
  CHECK(test::relativeError(lin.Bu, Bu) < 1e-7);
  V bad = q0;
  bad(3) = 0.01;
  CHECK_THROWS_WITH(linearize(arm, bad), Catch::Contains("q0[3]"));
}

TEST_CASE("arm-level modes: one link reproduces its clamped-mass modes; theta2 changes them",
          "[linearization]") {
  ArmParameters p = deLucaSiciliano1991Arm(3);
  p.links.resize(1);
  const Arm<1, 3> one(p);
  const ArmModes clamped = armModes(one, Arm<1, 3>::Vector::Zero(), true);
  for (int j = 0; j < 3; ++j)
    CHECK(clamped.frequencyHz(j) == Approx(one.modeSet(0).frequencyHz()(j)).epsilon(1e-12));

  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  using V = Arm<2, 2>::Vector;
  V extended = V::Zero(), right = V::Zero();
  right(1) = M_PI / 2;
  const ArmModes free0 = armModes(arm, extended, false), free90 = armModes(arm, right, false);
  const ArmModes c0 = armModes(arm, extended, true), c90 = armModes(arm, right, true);
  INFO("joints clamped, theta2 = 0: " << c0.frequencyHz.transpose()
                                      << "; pi/2: " << c90.frequencyHz.transpose());
  INFO("joints free, theta2 = 0: " << free0.frequencyHz.transpose()
                                   << "; pi/2: " << free90.frequencyHz.transpose());
  CHECK(free0.frequencyHz(0) < 1e-6);
  CHECK(free0.frequencyHz(1) < 1e-6);
  CHECK(free0.frequencyHz(5) > 25.0);  // the coupled 29 Hz mode of the free-joint arm
  CHECK(std::abs(c0.frequencyHz(0) - c90.frequencyHz(0)) > 0.01);  // configuration dependence
  // undamped linearisation: eigenvalues of A are +-i omega of the free-joint modes
  const auto lin = linearize(arm, right);
  const Eigen::VectorXcd lambda = Eigen::EigenSolver<Eigen::MatrixXd>(lin.A).eigenvalues();
  double largest = 0.0;
  for (int k = 0; k < lambda.size(); ++k) largest = std::max(largest, std::abs(lambda(k).imag()));
  CHECK(largest / (2 * M_PI) == Approx(free90.frequencyHz(5)).epsilon(1e-8));
  // the mode vectors satisfy K v = w^2 B v
  const Eigen::MatrixXd B = inertia(arm, right);
  const Eigen::MatrixXd K = arm.stiffness().asDiagonal();
  for (int j = 2; j < 6; ++j) {
    const Eigen::VectorXd v = free90.shapes.col(j);
    const double w2 = std::pow(2 * M_PI * free90.frequencyHz(j), 2);
    CHECK((K * v - w2 * B * v).norm() < 1e-9 * (K * v).norm());
  }
}
