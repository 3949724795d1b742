// The composite-body evaluation of the first-order model (composite_dynamics.hpp) against the
// coefficient table and the generated kernels: B, h and forward dynamics, fixed and run-time
// sizes, per-link mode counts, rigid links, with gravity; and the default choice between them.
#include <algorithm>
#include <catch2/catch.hpp>
#include <limits>

#include "support.hpp"

using namespace flexlink;

namespace {

ArmParameters repeatedPaperLink(int links, int modes) {
  ArmParameters p = deLucaSiciliano1991Arm(modes);
  p.links.resize(static_cast<std::size_t>(links), p.links.front());
  return p;
}

// Composite bodies against the table (two plans on one arm), at random states; the automatic
// plan is the one the arm chooses.
template <class ArmT>
void compareWithTable(const ArmT& arm, unsigned seed, int trials = 3) {
  using V = typename ArmT::Vector;
  using JV = typename ArmT::JointVector;
  ArmData<ArmT, plan::Table> table = createData<plan::Table>(arm);
  ArmData<ArmT, plan::Composite> composite = createData<plan::Composite>(arm);
  REQUIRE(composite.composite.has_value());
  // a state of NaN first: it gives NaN (and false: B is not known to be positive definite,
  // except for one link, whose B is constant), and nothing of it stays in the workspace
  // (compositeInertia writes parts of its scratch only)
  const V bad = V::Constant(arm.coordinates(), std::numeric_limits<double>::quiet_NaN());
  const bool badOk = forwardDynamics(arm, composite, bad, bad, JV::Zero(arm.links()));
  CHECK((!badOk || arm.links() == 1));
  CHECK(composite.B.hasNaN());
  CHECK(composite.qdd.hasNaN());
  std::mt19937 rng(seed);
  for (int trial = 0; trial < trials; ++trial) {
    // (deflections of realistic size: far larger ones make B of the longer arms indefinite)
    const V q = test::randomCoordinates<V>(rng, arm.links(), arm.coordinates(), 0.01);
    const V qd = test::randomCoordinates<V>(rng, arm.links(), arm.coordinates(), 1.0);
    const JV u = JV::Random(arm.links());
    const typename ArmT::Matrix Bt = inertia(arm, table, q);
    const V ht = nonlinearEffects(arm, table, q, qd);
    REQUIRE(forwardDynamics(arm, table, q, qd, u));
    const V ft = table.qdd, taut = inverseDynamics(arm, table, q, qd, ft);
    const typename ArmT::Matrix Bc = inertia(arm, composite, q);
    const V hc = nonlinearEffects(arm, composite, q, qd);
    REQUIRE(forwardDynamics(arm, composite, q, qd, u));
    const V fc = composite.qdd;
    CHECK(test::relativeError(Bc, Bt) < 1e-12);
    // (relative to |h|, or to |B| |qd|^2 where h vanishes: one link has h = 0 exactly)
    const double hScale = std::max(ht.norm(), 1e-3 * Bt.norm() * qd.squaredNorm());
    CHECK((hc - ht).norm() < 1e-12 * hScale);
    CHECK(test::relativeError(composite.B, Bc) < 1e-15);  // (forward dynamics leaves them)
    CHECK(test::relativeError(composite.h, hc) < 1e-15);
    // forward dynamics: the table's equations of motion hold with the composite result to
    // 1e-12 backward error, |B| |qdd| (its difference from the table's result is bounded by
    // cond(B) times that)
    const V residual = inverseDynamics(arm, table, q, qd, fc) - taut;
    CHECK(residual.norm() < 1e-12 * (taut.norm() + Bt.norm() * ft.norm()));
    CHECK(test::relativeError(fc, ft) < 1e-6);
    // the by-value functions take the automatic plan: composite bodies or the table here
    const V chosen = arm.usesCompositeBodies() ? fc : ft;
    if (!arm.usesGeneratedKernel()) {
      CHECK(test::relativeError(forwardDynamics(arm, q, qd, u), chosen) < 1e-15);
      CHECK(test::relativeError(inertia(arm, q), arm.usesCompositeBodies() ? Bc : Bt) < 1e-15);
    }
  }
}

}  // namespace

TEST_CASE("composite bodies give the table's B, h and forward dynamics", "[composite]") {
  SECTION("sizes with a generated kernel, fixed") {
    compareWithTable(Arm<1, 1>(repeatedPaperLink(1, 1)), 1);
    compareWithTable(Arm<1, 3>(repeatedPaperLink(1, 3)), 2);
    compareWithTable(Arm<2, 2>(deLucaSiciliano1991Arm()), 3);
    compareWithTable(Arm<3, 3>(repeatedPaperLink(3, 3)), 4);
  }
  SECTION("larger arms, run-time sizes") {
    compareWithTable(DynamicArm(repeatedPaperLink(4, 3)), 5);
    compareWithTable(DynamicArm(repeatedPaperLink(4, 5)), 6, 2);
    compareWithTable(DynamicArm(repeatedPaperLink(6, 5)), 7, 1);
    compareWithTable(Arm<3, 5>(repeatedPaperLink(3, 5)), 8);
    compareWithTable(Arm<4, 5>(repeatedPaperLink(4, 5)), 15, 2);  // (Schur size 18: L D L^T)
  }
  SECTION("per-link mode counts, rigid links, random parameters, gravity") {
    std::mt19937 rng(9);
    compareWithTable(Arm<3, 2, 0, 3>(test::randomArm(rng, {2, 0, 3})), 10);
    compareWithTable(DynamicArm(test::randomArm(rng, {0, 4, 1, 2})), 11);
    compareWithTable(DynamicArm(test::randomArm(rng, {3, 2, 2, 0})), 12);  // last link rigid
    compareWithTable(DynamicArm(test::randomArm(rng, {0, 0})), 13);        // a rigid arm
    ArmParameters vertical = test::randomArm(rng, {2, 3, 1});
    vertical.gravity = {0.0, -9.81};
    compareWithTable(DynamicArm(vertical), 14);
  }
}

TEST_CASE("composite bodies agree with the generated kernel", "[composite]") {
  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  REQUIRE(arm.usesGeneratedKernel());
  std::mt19937 rng(21);
  using V = Arm<2, 2>::Vector;
  const V q = test::randomCoordinates<V>(rng, 2, 6, 0.05);
  const V qd = test::randomCoordinates<V>(rng, 2, 6, 1.0);
  const Arm<2, 2>::Matrix Bk = inertia(arm, q);
  const V hk = bias(arm, q, qd);
  ArmData<Arm<2, 2>, plan::Composite> composite = createData<plan::Composite>(arm);
  CHECK(test::relativeError(inertia(arm, composite, q), Bk) < 1e-12);
  CHECK(test::relativeError(nonlinearEffects(arm, composite, q, qd), hk) < 1e-12);
}

TEST_CASE("the default evaluation: kernel, else composite bodies for large tables", "[composite]") {
  CHECK(Arm<2, 2>(deLucaSiciliano1991Arm()).usesGeneratedKernel());
  CHECK_FALSE(Arm<2, 2>(deLucaSiciliano1991Arm()).usesCompositeBodies());
  CHECK_FALSE(DynamicArm(repeatedPaperLink(5, 1)).usesCompositeBodies());  // 100 terms per N
  CHECK(DynamicArm(repeatedPaperLink(3, 4)).usesCompositeBodies());        // 123 terms per N
  CHECK(DynamicArm(repeatedPaperLink(4, 5)).usesCompositeBodies());        // 490 terms per N
  CHECK(DynamicArm(repeatedPaperLink(6, 5)).usesCompositeBodies());
  ArmParameters nonlinear = repeatedPaperLink(6, 5);
  nonlinear.model = ArmModel::Nonlinear;
  const DynamicArm arm(nonlinear);
  CHECK_FALSE(arm.usesCompositeBodies());  // its own recursion
  CHECK_THROWS_WITH(createData<plan::Composite>(arm),
                    Catch::Contains("plan Composite") && Catch::Contains("first-order model"));
  CHECK_THROWS_WITH(createData<plan::Nonlinear>(DynamicArm(repeatedPaperLink(2, 2))),
                    Catch::Contains("plan Nonlinear"));
  CHECK_NOTHROW(createData<plan::Nonlinear>(arm));
}
