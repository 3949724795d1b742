// The composite-body evaluation of the first-order model (composite_dynamics.hpp) against the
// coefficient table and the generated kernels: B, h and forward dynamics, fixed and run-time
// sizes, per-link mode counts, rigid links, with gravity; and the default choice between them.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdint>
#include <limits>
#include <memory>
#include <new>
#include <vector>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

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

// A workspace constructed in memory that holds NaN (its inline members, by placement new, and
// its heap blocks, by glibc's M_PERTURB where the allocator honours it): anything an evaluation
// reads before it writes it (the number types and the scratch are left uninitialised on
// purpose) then comes out NaN.
template <class Data>
class PoisonedWorkspace {
 public:
  template <class ArmT>
  explicit PoisonedWorkspace(const ArmT& arm)
      : memory_(sizeof(Data) / sizeof(double) + 16, std::numeric_limits<double>::quiet_NaN()) {
    void* at = memory_.data();
    std::size_t space = memory_.size() * sizeof(double);
    at = std::align(64, sizeof(Data), at, space);
    REQUIRE(at != nullptr);
#if defined(__GLIBC__)
    mallopt(M_PERTURB, 0x100);  // (allocations filled with bytes 0xff: NaN doubles)
#endif
    data_ = new (at) Data(arm);
#if defined(__GLIBC__)
    mallopt(M_PERTURB, 0);
#endif
  }
  ~PoisonedWorkspace() { data_->~Data(); }
  PoisonedWorkspace(const PoisonedWorkspace&) = delete;
  PoisonedWorkspace& operator=(const PoisonedWorkspace&) = delete;
  Data& operator*() noexcept { return *data_; }

 private:
  std::vector<double> memory_;
  Data* data_ = nullptr;
};

// The first evaluations through a poisoned workspace equal those through a fresh one, bit for
// bit, and are finite: B, h, forward and inverse dynamics, by the given plan.
template <class Plan, class ArmT>
void firstUseReadsNothingUnwritten(const ArmT& arm, unsigned seed) {
  using V = typename ArmT::Vector;
  using JV = typename ArmT::JointVector;
  using Data = ArmData<ArmT, Plan>;
  std::mt19937 rng(seed);
  const V q = test::randomCoordinates<V>(rng, arm.links(), arm.coordinates(), 0.01);
  const V qd = test::randomCoordinates<V>(rng, arm.links(), arm.coordinates(), 1.0);
  const JV u = JV::Random(arm.links());
  Data fresh = createData<Plan>(arm);
  PoisonedWorkspace<Data> poisoned(arm);
  Data& data = *poisoned;
  REQUIRE(forwardDynamics(arm, data, q, qd, u));
  REQUIRE(forwardDynamics(arm, fresh, q, qd, u));
  CHECK(data.qdd.allFinite());
  CHECK(data.B.allFinite());
  CHECK(data.h.allFinite());
  CHECK(data.qdd == fresh.qdd);
  CHECK(data.B == fresh.B);
  CHECK(data.h == fresh.h);
  PoisonedWorkspace<Data> second(arm);  // (each call on a first use)
  const typename ArmT::Matrix B = inertia(arm, *second, q);
  CHECK(B == fresh.B);
  PoisonedWorkspace<Data> third(arm);
  const V h = nonlinearEffects(arm, *third, q, qd);
  CHECK(h == fresh.h);
  PoisonedWorkspace<Data> fourth(arm);
  const V tau = inverseDynamics(arm, *fourth, q, qd, fresh.qdd);
  CHECK(tau.allFinite());
  CHECK(tau == inverseDynamics(arm, fresh, q, qd, fresh.qdd));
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

TEST_CASE("a workspace's first use reads nothing it has not written", "[composite][workspace]") {
  SECTION("fixed sizes") {
    const Arm<2, 2> paper(deLucaSiciliano1991Arm());
    firstUseReadsNothingUnwritten<plan::Automatic>(paper, 31);  // (the kernel)
    firstUseReadsNothingUnwritten<plan::Composite>(paper, 32);
    firstUseReadsNothingUnwritten<plan::Table>(paper, 33);
    const Arm<3, 5> arm35(repeatedPaperLink(3, 5));
    firstUseReadsNothingUnwritten<plan::Automatic>(arm35, 34);  // (composite bodies)
    firstUseReadsNothingUnwritten<plan::Table>(arm35, 35);
    const Arm<6, 4> arm64(repeatedPaperLink(6, 4));  // (Schur size 25: padded L D L^T)
    firstUseReadsNothingUnwritten<plan::Automatic>(arm64, 36);
  }
  SECTION("run-time sizes") {
    const DynamicArm paper(deLucaSiciliano1991Arm());
    firstUseReadsNothingUnwritten<plan::Automatic>(paper, 37);
    const DynamicArm arm45(repeatedPaperLink(4, 5));
    firstUseReadsNothingUnwritten<plan::Automatic>(arm45, 38);
    firstUseReadsNothingUnwritten<plan::Table>(arm45, 39);
  }
}
