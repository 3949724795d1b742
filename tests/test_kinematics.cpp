// Kinematics of eqs. (1)-(7): positions, the tip Jacobian and point Jacobians.
#include <catch2/catch.hpp>

#include "support.hpp"

using namespace flexlink;
using flexlink::test::randomArm;
using flexlink::test::randomCoordinates;

TEST_CASE("tip and point Jacobians equal finite differences of the positions", "[kinematics]") {
  std::mt19937 rng(21);
  double worst = 0.0;
  for (const auto& modes : std::vector<std::vector<int>>{{2, 2}, {1, 3, 2}, {0, 2}}) {
    const DynamicArm arm(randomArm(rng, modes));
    const int n = arm.links(), N = arm.coordinates();
    for (int s = 0; s < 30; ++s) {
      const Eigen::VectorXd q = randomCoordinates<Eigen::VectorXd>(rng, n, N, 0.1);
      const Eigen::MatrixXd J = tipJacobian(arm, q);
      Eigen::MatrixXd Jfd(2, N);
      const double h = 1e-6;
      for (int k = 0; k < N; ++k) {
        Eigen::VectorXd qp = q, qm = q;
        qp(k) += h;
        qm(k) -= h;
        Jfd.col(k) = (tipPosition(arm, qp) - tipPosition(arm, qm)) / (2 * h);
      }
      const double error = (J - Jfd).cwiseAbs().maxCoeff();
      worst = std::max(worst, error);
      REQUIRE(error < 1e-7);
      // a point in the middle of every link
      for (int i = 0; i < n; ++i) {
        const double x = 0.37 * arm.link(i).length;
        Eigen::MatrixXd Jp(2, N);
        pointJacobian(arm, i, x, q, Jp);
        for (int k = 0; k < N; ++k) {
          Eigen::VectorXd qp = q, qm = q;
          qp(k) += h;
          qm(k) -= h;
          const Eigen::Vector2d fd =
              (pointPosition(arm, i, x, qp) - pointPosition(arm, i, x, qm)) / (2 * h);
          REQUIRE((Jp.col(k) - fd).cwiseAbs().maxCoeff() < 1e-7);
        }
      }
    }
  }
  WARN("tip Jacobian vs finite differences: max error " << worst);
}

TEST_CASE("positions follow eqs. (1)-(3) on the paper's arm", "[kinematics][paper]") {
  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  using V = Arm<2, 2>::Vector;
  V q = V::Zero();
  CHECK((tipPosition(arm, q) - Eigen::Vector2d(1.0, 0.0)).norm() < 1e-15);
  q(0) = M_PI / 2;
  CHECK((tipPosition(arm, q) - Eigen::Vector2d(0.0, 1.0)).norm() < 1e-15);
  q.setZero();
  q(4) = 0.1;  // delta_21: tip of link 2 deflects by phi21e * 0.1
  const auto& set2 = arm.modeSet(1);
  CHECK(tipPosition(arm, q)(1) == Approx(0.1 * set2.tipValue()(0)).epsilon(1e-14));
  CHECK(tipDeflections(arm, q)(1) == Approx(0.1 * set2.tipValue()(0)).epsilon(1e-14));
  CHECK(linkDeflection(arm, 1, 0.5, q) == Approx(0.1 * set2.tipValue()(0)).epsilon(1e-12));
  CHECK(tipOrientation(arm, q) == Approx(0.1 * set2.tipSlope()(0)).epsilon(1e-14));
  q.setZero();
  q(2) = 0.1;  // delta_11: link 1 tip displaced and rotated; link 2 follows rigidly (E_1)
  const auto& set1 = arm.modeSet(0);
  const auto joints = jointPositions(arm, q);
  CHECK(joints(1, 1) == Approx(0.1 * set1.tipValue()(0)).epsilon(1e-14));
  CHECK(joints(1, 2) ==
        Approx(0.1 * set1.tipValue()(0) + 0.5 * 0.1 * set1.tipSlope()(0)).epsilon(1e-14));
  CHECK(joints(0, 2) == Approx(1.0).epsilon(1e-15));  // E_1 = I + y' S is linear: no shortening
}
