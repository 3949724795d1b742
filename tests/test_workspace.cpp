// ArmData, the workspace of forward dynamics: the same qdd as the by-value call, B, h + g and the
// factorisation of B left for the caller, fixed and run-time sizes, both models, with gravity,
// and no state carried from one call to the next.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <type_traits>

#include "flexlink/simulate/rk4.hpp"
#include "support.hpp"

using namespace flexlink;

namespace {

template <class ArmT, class V, class JV>
void checkAt(const ArmT& arm, ArmData<ArmT>& data, const V& q, const V& qd, const JV& u) {
  REQUIRE(forwardDynamics(arm, data, q, qd, u));
  const typename ArmT::Vector expected = forwardDynamics(arm, q, qd, u);
  CHECK(test::relativeError(data.qdd, expected) < 1e-12);
  // B and h + g of this state are left in the workspace
  CHECK(test::relativeError(data.B, inertia(arm, q)) < 1e-13);
  const typename ArmT::Vector hg = bias(arm, q, qd) + generalizedGravity(arm, q);
  CHECK(test::relativeError(data.h, hg) < 1e-12);
  // and so is the factorisation of B: B (B^-1 x) = x
  typename ArmT::Vector x = qd;
  data.factor.solveInPlace(arm, x);
  const typename ArmT::Vector back = data.B * x;
  CHECK(test::relativeError(back, qd) < 1e-11);
  // the equations of motion hold with the result
  const typename ArmT::Vector residual = inverseDynamics(arm, q, qd, data.qdd);
  double deflectionForce = 0.0, jointError = 0.0;  // (loops: GCC 12 misreads tail().norm())
  for (int k = 0; k < arm.coordinates(); ++k) {
    if (k < arm.links()) {
      jointError = std::max(jointError, std::abs(residual(k) - u(k)));
    } else {
      deflectionForce = std::max(deflectionForce, std::abs(residual(k)));
    }
  }
  const double scale = 1.0 + inverseDynamics(arm, q, qd, 0.0 * qd).cwiseAbs().maxCoeff();
  CHECK(deflectionForce < 1e-9 * scale);
  CHECK(jointError < 1e-9 * scale);
}

template <class Fixed>
void checkArm(const ArmParameters& parameters, unsigned seed) {
  const Fixed fixed(parameters);
  const DynamicArm dynamic(parameters);
  ArmData<Fixed> fixedData = createData(fixed);
  ArmData<DynamicArm> dynamicData = createData(dynamic);
  std::mt19937 rng(seed);
  for (int trial = 0; trial < 4; ++trial) {  // one workspace for all: nothing carries over
    using V = typename Fixed::Vector;
    const V q = test::randomCoordinates<V>(rng, fixed.links(), fixed.coordinates(), 0.05);
    const V qd = test::randomCoordinates<V>(rng, fixed.links(), fixed.coordinates(), 1.0);
    const typename Fixed::JointVector u = Fixed::JointVector::Random();
    checkAt(fixed, fixedData, q, qd, u);
    const Eigen::VectorXd qx = q, qdx = qd, ux = u;
    checkAt(dynamic, dynamicData, qx, qdx, ux);
    // (different factorisations, elimination and LLT: rounding times cond(B))
    CHECK(test::relativeError(dynamicData.qdd, fixedData.qdd) < 1e-9);
    CHECK(test::relativeError(dynamicData.B, fixedData.B) < 1e-13);
  }
}

}  // namespace

TEST_CASE("forward dynamics through ArmData equals the by-value call", "[workspace]") {
  ArmParameters paper = deLucaSiciliano1991Arm();
  SECTION("the paper's arm (generated kernel), both models") {
    checkArm<Arm<2, 2>>(paper, 1);
    paper.model = ArmModel::Nonlinear;
    checkArm<Arm<2, 2>>(paper, 2);
  }
  SECTION("in a vertical plane, both models") {
    ArmParameters vertical = test::verticalPaperArm();
    checkArm<Arm<2, 2>>(vertical, 3);
    vertical.model = ArmModel::Nonlinear;
    checkArm<Arm<2, 2>>(vertical, 4);
  }
  SECTION("per-link mode counts (coefficient table), with gravity") {
    std::mt19937 rng(11);
    ArmParameters arm = test::randomArm(rng, {2, 1, 3});
    arm.gravity = {0.0, -9.81};
    checkArm<Arm<3, 2, 1, 3>>(arm, 5);
    arm.model = ArmModel::Nonlinear;
    checkArm<Arm<3, 2, 1, 3>>(arm, 6);
  }
}

TEST_CASE("ArmData reports an indefinite B like the by-value call", "[workspace]") {
  // deflections far outside the first-order model's range make its B indefinite
  const DynamicArm arm(deLucaSiciliano1991Arm());
  ArmData<DynamicArm> data = createData(arm);
  // B is affine in the deflections: large ones along +d or -d make it indefinite (at bent
  // joints: with the joint angles 0 the paper's arm's deflection terms vanish)
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  bool found = false;
  for (double scale = 1.0; scale < 1e8 && !found; scale *= 4.0) {
    for (const double sign : {1.0, -1.0}) {
      q << 1.0, 1.0, sign * scale, -sign * scale, 0.5 * sign * scale, sign * scale;
      found = !inertiaPositiveDefinite(arm, q);
      if (found) break;
    }
  }
  REQUIRE(found);
  const Eigen::VectorXd qd = Eigen::VectorXd::Zero(6), u = Eigen::VectorXd::Zero(2);
  CHECK_FALSE(forwardDynamics(arm, data, q, qd, u));
  CHECK(data.qdd.array().isNaN().all());
  // an RK4 step from there says so and leaves NaN
  Rk4Data<DynamicArm> rk4(arm);
  const auto zero = [&u](double, const Eigen::VectorXd&, const Eigen::VectorXd&) { return u; };
  Eigen::VectorXd qs = q, qds = qd;
  CHECK_FALSE(rk4Step(arm, rk4, zero, 0.0, 1e-3, qs, qds));
  CHECK(qs.hasNaN());
  // and the workspaces work again at a valid state
  q.tail(4).setZero();
  CHECK(forwardDynamics(arm, data, q, qd, u));
  CHECK(data.qdd.allFinite());
  qs = q;
  qds = qd;
  CHECK(rk4Step(arm, rk4, zero, 0.0, 1e-3, qs, qds));
  CHECK(qs.allFinite());
}

TEST_CASE("ArmData keeps storage only for the algorithms its plan can run", "[workspace]") {
  // a fixed-size arm with a kernel never takes composite bodies under the automatic plan
  STATIC_REQUIRE(std::is_same_v<decltype(ArmData<Arm<2, 2>>::composite), detail::NoStorage>);
  STATIC_REQUIRE(
      std::is_same_v<decltype(ArmData<Arm<2, 2>, plan::Table>::nonlinear), detail::NoStorage>);
  STATIC_REQUIRE(!std::is_same_v<decltype(ArmData<Arm<3, 5>>::composite), detail::NoStorage>);
  STATIC_REQUIRE(!std::is_same_v<decltype(ArmData<DynamicArm>::composite), detail::NoStorage>);
  STATIC_REQUIRE(sizeof(ArmData<Arm<2, 2>>) < sizeof(ArmData<Arm<2, 2>, plan::Composite>));
  // and it holds what it needs: composite bodies for a large first-order arm, the recursion for
  // a nonlinear one
  std::mt19937 rng(7);
  const DynamicArm large(test::randomArm(rng, {5, 5, 5, 5}));
  REQUIRE(large.usesCompositeBodies());
  CHECK(createData(large).composite.has_value());
  ArmParameters paper = deLucaSiciliano1991Arm();
  paper.model = ArmModel::Nonlinear;
  const Arm<2, 2> nonlinear(paper);
  CHECK(createData(nonlinear).nonlinear.has_value());
  CHECK_FALSE(createData(DynamicArm(deLucaSiciliano1991Arm())).composite.has_value());
}
