// The parameter regressor: B qdd + h + K q + D qd + g = Y(q, qd, qdd) pi.
#include <Eigen/QR>
#include <Eigen/SVD>
#include <catch2/catch.hpp>

#include "support.hpp"

using namespace flexlink;

namespace {

template <class ArmT>
void checkRegressor(const ArmT& arm, std::mt19937& rng, int samples) {
  using V = typename ArmT::Vector;
  const Eigen::VectorXd pi = regressorParameters(arm);
  const auto layout = regressorLayout(arm);
  REQUIRE(pi.size() == static_cast<Eigen::Index>(layout.size()));
  const int N = arm.coordinates(), n = arm.links();
  RegressorMatrix<ArmT> Y(N, pi.size());
  Eigen::MatrixXd stacked(samples * N, pi.size());
  for (int s = 0; s < samples; ++s) {
    const V q = test::randomCoordinates<V>(rng, n, N, 0.05);
    const V qd = test::randomCoordinates<V>(rng, n, N, 1.0);
    const V qdd = test::randomCoordinates<V>(rng, n, N, 1.0);
    regressor(arm, q, qd, qdd, Y);
    const V tau = inverseDynamics(arm, q, qd, qdd);
    const V predicted = Y * pi;
    CHECK(test::relativeError(predicted, tau) < 1e-12);
    stacked.middleRows(s * N, N) = Y;
  }
  // identifiability: the columns are independent on random data (scaled to unit norm)
  const Eigen::VectorXd norms = stacked.colwise().norm();
  const Eigen::MatrixXd scaled = stacked * norms.cwiseInverse().asDiagonal();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled);
  const Eigen::VectorXd sv = svd.singularValues();
  INFO(pi.size() << " parameters, singular values of the scaled regressor from "
                 << sv(sv.size() - 1) << " to " << sv(0));
  CHECK(sv(sv.size() - 1) > 1e-6 * sv(0));
  // the rank check can fail: a column that is a combination of two others is detected
  Eigen::MatrixXd dependent(scaled.rows(), scaled.cols() + 1);
  dependent << scaled, scaled.col(0) - 2.0 * scaled.col(1);
  const Eigen::VectorXd sv2 = Eigen::JacobiSVD<Eigen::MatrixXd>(dependent).singularValues();
  CHECK(sv2(sv2.size() - 1) < 1e-12 * sv2(0));
}

}  // namespace

TEST_CASE("Y pi equals the dynamics and the columns of Y are independent", "[regressor]") {
  std::mt19937 rng(21);
  ArmParameters paper = deLucaSiciliano1991Arm();
  paper.damping = Damping{{0.01, 0.02}, Damping::Structural::SqrtStiffness, 0.1};
  checkRegressor(Arm<2, 2>(paper), rng, 60);
  ArmParameters p3 = test::randomArm(rng, {2, 1, 3});
  p3.damping = Damping{{0.1, 0.2, 0.3}, Damping::Structural::ModalRatio, 0.02};
  p3.gravity = {2.0, -9.81};
  p3.boundary.firstMoment = BoundaryConditions::FirstMoment::ExactAtReference;
  checkRegressor(Arm<3, 2, 1, 3>(p3), rng, 60);
  checkRegressor(Arm<1, 0>(test::randomArm(rng, {0})), rng, 20);  // rigid link
  ArmParameters vertical = test::verticalPaperArm(3);
  checkRegressor(DynamicArm(vertical), rng, 60);
}

TEST_CASE("Y pi equals the paper's explicit two-link model", "[regressor]") {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.damping = Damping{{0.01, 0.02}, Damping::Structural::SqrtStiffness, 0.1};
  const Arm<2, 2> arm(p);
  const TwoLinkExplicitModel paper(arm);
  using V = Arm<2, 2>::Vector;
  const Eigen::VectorXd pi = regressorParameters(arm);
  RegressorMatrix<Arm<2, 2>> Y(6, pi.size());
  std::mt19937 rng(22);
  for (int s = 0; s < 200; ++s) {
    const V q = test::randomCoordinates<V>(rng, 2, 6, 0.1);
    const V qd = test::randomCoordinates<V>(rng, 2, 6, 2.0);
    const V qdd = test::randomCoordinates<V>(rng, 2, 6, 2.0);
    regressor(arm, q, qd, qdd, Y);
    const V tau = paper.inertia(q) * qdd + paper.bias(q, qd) + arm.stiffness().cwiseProduct(q) +
                  arm.damping() * qd;
    const V predicted = Y * pi;
    CHECK(test::relativeError(predicted, tau) < 1e-12);
  }
}

TEST_CASE("the parameter layout is set by the arm's sizes, not its values", "[regressor]") {
  std::mt19937 rng(23);
  const auto paper = regressorLayout(Arm<2, 2>(deLucaSiciliano1991Arm()));
  for (int trial = 0; trial < 5; ++trial) {
    const auto other = regressorLayout(Arm<2, 2>(test::randomArm(rng, {2, 2})));
    REQUIRE(other.size() == paper.size());
    for (std::size_t k = 0; k < paper.size(); ++k)
      CHECK(other[k].description == paper[k].description);
  }
  // a readable name for every parameter, e.g. a first-order coupling of joint 1 with link 2's
  // first mode through link 1's tip deflection
  bool found = false;
  for (const auto& p : paper) found |= p.description == "B(theta1,delta2_1) x sin(theta2) delta1_1";
  INFO("first entries: " << paper[0].description << "; " << paper[1].description);
  CHECK(paper.size() == 74 + 4 + 6);
  CHECK(found);
}
