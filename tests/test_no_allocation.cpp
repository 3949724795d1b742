// The real-time contract: evaluation functions allocate nothing for fixed sizes, and forward
// dynamics through an ArmData workspace allocates nothing for run-time sizes either. Eigen's
// runtime check (EIGEN_RUNTIME_NO_MALLOC) and a counting global operator new both watch.
#define EIGEN_RUNTIME_NO_MALLOC
#include <catch2/catch.hpp>
#include <type_traits>

#include "counting_allocator.hpp"
#include "flexlink/arm/joint_space_dynamics.hpp"
#include "flexlink/arm/validity.hpp"
#include "flexlink/joints/elastic_joint_dynamics.hpp"
#include "flexlink/simulate/inputs.hpp"
#include "flexlink/simulate/rk4.hpp"
#include "flexlink/simulate/rk4_linearization.hpp"
#include "support.hpp"

using namespace flexlink;

namespace {

template <class F>
long allocationsDuring(F&& f) {
  Eigen::internal::set_is_malloc_allowed(false);
  const long before = test::allocationCount();
  f();
  const long after = test::allocationCount();
  Eigen::internal::set_is_malloc_allowed(true);
  return after - before;
}

// A random state (angles in [-pi, pi], deflections up to `deflection`, rates up to 1) and the
// input 0.1 at every joint, all drawn before anything is watched.
template <class ArmT>
struct State {
  typename ArmT::Vector q, qd;
  typename ArmT::JointVector u;
  State(const ArmT& arm, unsigned seed, double deflection) {
    std::mt19937 rng(seed);
    q = test::randomCoordinates<typename ArmT::Vector>(rng, arm.links(), arm.coordinates(),
                                                       deflection);
    qd = test::randomCoordinates<typename ArmT::Vector>(rng, arm.links(), arm.coordinates(), 1.0);
    u = ArmT::JointVector::Constant(arm.links(), 0.1);
  }
};

template <class ArmT>
void checkArm(const ArmT& arm) {
  using V = typename ArmT::Vector;
  using JV = typename ArmT::JointVector;
  const State<ArmT> state(arm, 1, 0.05);
  const V& q = state.q;
  const V& qd = state.qd;
  const JV& u = state.u;
  double sink = 0.0;
  CHECK(allocationsDuring([&] { sink += inertia(arm, q).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += bias(arm, q, qd).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += coriolisMatrix(arm, q, qd).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += inertiaRate(arm, q, qd).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += forwardDynamics(arm, q, qd, u).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += inverseDynamics(arm, q, qd, qd).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += totalEnergy(arm, q, qd); }) == 0);
  CHECK(allocationsDuring([&] { sink += generalizedGravity(arm, q).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += gravityStiffness(arm, q).sum(); }) == 0);
  CHECK(allocationsDuring(
            [&] { sink += gravitationalEnergy(arm, q) + firstMoment(arm, q).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += tipJacobian(arm, q).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += tipPosition(arm, q).sum() + tipOrientation(arm, q); }) ==
        0);
  CHECK(allocationsDuring([&] { sink += tipVelocity(arm, q, qd).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += jointPositions(arm, q).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += tipDeflections(arm, q).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += pointPosition(arm, 0, 0.2, q).sum(); }) == 0);
  CHECK(allocationsDuring([&] {
          typename ArmT::Traits::TipJacobian J;
          pointJacobian(arm, arm.links() - 1, 0.3, q, J);
          sink += J.sum();
        }) == 0);
  if (!arm.usesRecursion()) {  // (the regressor is the first-order model's)
    RegressorMatrix<ArmT> Y(arm.coordinates(),
                            static_cast<Eigen::Index>(regressorLayout(arm).size()));
    CHECK(allocationsDuring([&] {
            regressor(arm, q, qd, qd, Y);
            sink += Y.sum();
          }) == 0);
  }
  CHECK(allocationsDuring([&] { sink += inertiaPositiveDefinite(arm, q); }) == 0);
  CHECK(allocationsDuring([&] { sink += modelValidity(arm, q).eigenvalueRatio(); }) == 0);
  V qdd;
  ArmData<ArmT> workspace = createData(arm);
  CHECK(allocationsDuring([&] {
          sink += forwardDynamics(arm, workspace, q, qd, u) ? workspace.qdd.sum() : 0.0;
        }) == 0);
  CHECK(allocationsDuring([&] { sink += forwardDynamics(arm, q, qd, u, qdd) ? qdd.sum() : 0.0; }) ==
        0);
  CHECK(allocationsDuring([&] {
          const auto id = jointSpaceInverseDynamics(arm, q, qd, u);
          sink += id.torque.sum() + id.acceleration.sum();
        }) == 0);
  typename ArmT::Matrix dTauDq, dTauDqd;
  CHECK(allocationsDuring([&] {
          inverseDynamicsDerivatives(arm, q, qd, qd, dTauDq, dTauDqd);
          sink += dTauDq.sum() + dTauDqd.sum();
        }) == 0);
  ForwardDynamicsDerivatives<ArmT> derivatives;
  CHECK(allocationsDuring([&] {
          sink += forwardDynamicsDerivatives(arm, q, qd, u, derivatives)
                      ? derivatives.dqddDq.sum() + derivatives.dqddDu.sum()
                      : 0.0;
        }) == 0);
  DerivativesData<ArmT> data = createDerivativesData(arm);  // (allocates: setup)
  CHECK(allocationsDuring([&] {
          sink += forwardDynamicsDerivatives(arm, data, q, qd, u) ? data.dqddDq.sum() : 0.0;
        }) == 0);
  CHECK(allocationsDuring([&] { sink += coriolisMatrix(arm, data, q, qd).sum(); }) == 0);
  Rk4Linearization<ArmT> step;
  CHECK(allocationsDuring([&] {
          sink += rk4Linearization(arm, data, 1e-3, q, qd, u, step) ? step.A.sum() : 0.0;
        }) == 0);
  CHECK(allocationsDuring([&] {
          sink += rk4Linearization(arm, 1e-3, q, qd, u, step) ? step.A.sum() + step.Bu.sum() : 0.0;
        }) == 0);
  // Map inputs bind without copies or allocation
  const Eigen::Map<const V> qm(q.data()), qdm(qd.data());
  CHECK(allocationsDuring([&] { sink += forwardDynamics(arm, qm, qdm, u).sum(); }) == 0);
  // one RK4 step with a profile input and with a controller lambda
  V qs = q, qds = qd;
  Rk4Data<ArmT> rk4(arm);
  const auto profile = TorqueProfile<ArmT::Traits::links>::bangBang(JV::Constant(0.2), 0.5, 1.0);
  auto controller = [](double, const V& x, const V&) {
    return JV(-x.template head<ArmT::Traits::links>());
  };
  CHECK(allocationsDuring([&] { sink += rk4Step(arm, rk4, profile, 0.0, 1e-3, qs, qds); }) == 0);
  CHECK(allocationsDuring([&] {
          sink += rk4Step(arm, rk4, controller, 0.0, 1e-3, qs, qds, InputSampling::EveryStage);
        }) == 0);
  CHECK(std::isfinite(sink));
}

}  // namespace

TEST_CASE("the counting allocator sees an allocation", "[realtime]") {
  // the instrument itself must be able to fail
  // (the pointer escapes to a volatile: clang removes an allocation nobody can observe)
  static double* volatile escaped = nullptr;
  const auto count = allocationsDuring([] {
    Eigen::internal::set_is_malloc_allowed(true);
    std::vector<double> v(100);
    escaped = v.data();
  });
  CHECK(count > 0);
  CHECK(escaped != nullptr);
}

TEST_CASE("evaluation functions allocate nothing for fixed sizes", "[realtime]") {
  checkArm(Arm<2, 2>(deLucaSiciliano1991Arm()));
  checkArm(Arm<2, 2>(test::verticalPaperArm()));  // with gravity
  std::mt19937 rng(3);
  checkArm(Arm<3, 2, 1, 3>(test::randomArm(rng, {2, 1, 3})));
  checkArm(Arm<1, 4>(test::randomArm(rng, {4})));
  // the nonlinear model, also with gravity and with one link rigid
  ArmParameters nonlinear = deLucaSiciliano1991Arm();
  nonlinear.model = ArmModel::Nonlinear;
  checkArm(Arm<2, 2>(nonlinear));
  ArmParameters vertical = test::verticalPaperArm();
  vertical.model = ArmModel::Nonlinear;
  checkArm(Arm<2, 2>(vertical));
  ArmParameters mixed = test::randomArm(rng, {0, 3});
  mixed.model = ArmModel::Nonlinear;
  checkArm(Arm<2, 0, 3>(mixed));
  // the geometrically exact model likewise
  for (ArmParameters* p : {&nonlinear, &vertical, &mixed}) p->model = ArmModel::GeometricallyExact;
  checkArm(Arm<2, 2>(nonlinear));
  checkArm(Arm<2, 2>(vertical));
  checkArm(Arm<2, 0, 3>(mixed));
  const Arm<2, 2> arm(deLucaSiciliano1991Arm());
  const TwoLinkExplicitModel paper(arm);
  const Arm<2, 2>::Vector q = Arm<2, 2>::Vector::Constant(0.05);
  double sink = 0.0;
  CHECK(allocationsDuring(
            [&] { sink += paper.forwardDynamics(q, q, Eigen::Vector2d(0.1, 0.1)).sum(); }) == 0);
  CHECK(std::isfinite(sink));
}

namespace {
// The workspace functions of one plan, if it can evaluate the arm: nothing allocated after
// createData<Plan>. Returns whether the plan was checked.
template <class Plan, class ArmT>
bool checkPlan(const ArmT& arm, const State<ArmT>& state) {
  if constexpr (!std::is_same_v<Plan, plan::Kernel> || ArmT::Kernel::available ||
                !ArmT::Traits::fixedSize) {
    if (!planMismatch<Plan>(arm).empty()) return false;
    INFO("plan " << Plan::name);
    ArmData<ArmT, Plan> data = createData<Plan>(arm);
    const auto& q = state.q;
    const auto& qd = state.qd;
    double sink = 0.0;
    CHECK(allocationsDuring([&] {
            sink += forwardDynamics(arm, data, q, qd, state.u) ? data.qdd.sum() : 0.0;
          }) == 0);
    CHECK(allocationsDuring([&] { sink += inertia(arm, data, q).sum(); }) == 0);
    CHECK(allocationsDuring([&] { sink += nonlinearEffects(arm, data, q, qd).sum(); }) == 0);
    CHECK(allocationsDuring([&] { sink += inverseDynamics(arm, data, q, qd, qd).sum(); }) == 0);
    CHECK(std::isfinite(sink));
    return true;
  }
  return false;
}

// The derivatives' workspace (both models): nothing allocated after setup.
template <class ArmT>
void checkDerivativesWorkspace(const ArmT& arm, const State<ArmT>& state,
                               const typename ArmT::Vector& qdd) {
  const auto& q = state.q;
  const auto& qd = state.qd;
  DerivativesData<ArmT> derivatives = createDerivativesData(arm);
  bool ok = false;
  CHECK(allocationsDuring(
            [&] { ok = forwardDynamicsDerivatives(arm, derivatives, q, qd, state.u); }) == 0);
  CHECK(ok);
  CHECK(derivatives.dqddDq.allFinite());
  // (the same plan as `qdd`'s, on the same arm: equal to rounding)
  CHECK(derivatives.qdd.isApprox(qdd, 1e-13));
  CHECK(allocationsDuring([&] { inverseDynamicsDerivatives(arm, derivatives, q, qd, qd); }) == 0);
  CHECK(allocationsDuring([&] { coriolisMatrix(arm, derivatives, q, qd); }) == 0);
  CHECK(derivatives.C.allFinite());
}

// Forward dynamics through the workspace: nothing allocated after createData, for any sizes
// and every plan that serves the arm.
template <class ArmT>
void checkWorkspace(const ArmT& arm) {
  const State<ArmT> state(arm, 5, 0.01);
  const auto& q = state.q;
  const auto& qd = state.qd;
  const auto& u = state.u;
  const int checked = checkPlan<plan::Kernel>(arm, state) + checkPlan<plan::Composite>(arm, state) +
                      checkPlan<plan::Table>(arm, state) + checkPlan<plan::Nonlinear>(arm, state);
  // every plan that serves the arm: the recursion of a nonlinear arm, else composite bodies,
  // the table and the kernel where the sizes have one
  CHECK(checked == (arm.usesRecursion() ? 1 : (arm.usesGeneratedKernel() ? 3 : 2)));
  ArmData<ArmT> data = createData(arm);
  bool ok = false;
  CHECK(allocationsDuring([&] { ok = forwardDynamics(arm, data, q, qd, u); }) == 0);
  CHECK(ok);
  CHECK(data.qdd.allFinite());
  CHECK(allocationsDuring([&] { data.factor.solveInPlace(arm, data.h); }) == 0);
  // the derivatives' workspace, run-time sizes (fixed sizes: checkArm)
  if constexpr (!ArmT::Traits::fixedSize) {
    checkDerivativesWorkspace(arm, state, data.qdd);
  }
  // an RK4 step through its workspace, with an input that returns a stored torque
  typename ArmT::Vector qs = q, qds = qd;
  Rk4Data<ArmT> rk4(arm);
  const auto input = [&u](double, const typename ArmT::Vector&,
                          const typename ArmT::Vector&) -> const typename ArmT::JointVector& {
    return u;
  };
  // (a step short enough for the stiffest random arm: RK4 at 1 ms diverges on its top modes)
  const double dt = 1e-5;
  ok = false;
  CHECK(allocationsDuring([&] { ok = rk4Step(arm, rk4, input, 0.0, dt, qs, qds); }) == 0);
  CHECK(ok);
  CHECK(allocationsDuring([&] {
          ok = rk4Step(arm, rk4, input, 0.0, dt, qs, qds, InputSampling::EveryStage);
        }) == 0);
  CHECK(ok);
  CHECK(qs.allFinite());
}
}  // namespace

TEST_CASE("forward dynamics and RK4 through workspaces allocate nothing, also for DynamicArm",
          "[realtime]") {
  checkWorkspace(Arm<2, 2>(deLucaSiciliano1991Arm()));
  checkWorkspace(DynamicArm(deLucaSiciliano1991Arm()));
  checkWorkspace(DynamicArm(test::verticalPaperArm()));  // with gravity
  std::mt19937 rng(7);
  checkWorkspace(DynamicArm(test::randomArm(rng, {2, 1, 3})));  // table path, per-link modes
  checkWorkspace(DynamicArm(test::randomArm(rng, {3, 3, 3, 2})));
  checkWorkspace(Arm<3, 2, 1, 3>(test::randomArm(rng, {2, 1, 3})));
  // composite bodies (the default for large tables), run-time and fixed sizes
  ArmParameters large = deLucaSiciliano1991Arm(5);
  large.links.resize(4, large.links.front());
  const DynamicArm composite(large);
  REQUIRE(composite.usesCompositeBodies());
  checkWorkspace(composite);
  // (fixed sizes: every plan through checkWorkspace; the by-value functions' composite bodies)
  ArmParameters fourByTwo = deLucaSiciliano1991Arm(2);
  fourByTwo.links.resize(4, fourByTwo.links.front());
  const Arm<4, 2> fixed(fourByTwo);
  REQUIRE(fixed.usesCompositeBodies());  // 118 terms per coordinate
  checkWorkspace(fixed);
  const State<Arm<4, 2>> state(fixed, 9, 0.01);
  double sink = 0.0;
  CHECK(allocationsDuring([&] { sink += inertia(fixed, state.q).sum(); }) == 0);
  CHECK(allocationsDuring([&] { sink += bias(fixed, state.q, state.qd).sum(); }) == 0);
  CHECK(allocationsDuring(
            [&] { sink += forwardDynamics(fixed, state.q, state.qd, state.u).sum(); }) == 0);
  CHECK(std::isfinite(sink));
  // the nonlinear model: the paper's arm, with gravity, and per-link mode counts with a rigid
  // link (its recursion works in views of the workspace's storage of the largest link)
  ArmParameters nonlinear = deLucaSiciliano1991Arm();
  nonlinear.model = ArmModel::Nonlinear;
  checkWorkspace(Arm<2, 2>(nonlinear));
  checkWorkspace(DynamicArm(nonlinear));
  ArmParameters vertical = test::verticalPaperArm();
  vertical.model = ArmModel::Nonlinear;
  checkWorkspace(DynamicArm(vertical));
  ArmParameters mixed = test::randomArm(rng, {3, 0, 1});
  mixed.model = ArmModel::Nonlinear;
  const DynamicArm mixedArm(mixed);
  REQUIRE(mixedArm.isNonlinear());
  checkWorkspace(mixedArm);
  checkWorkspace(Arm<3, 3, 0, 1>(mixed));
  // 11 coordinates: the derivatives' dual numbers in two passes of 8 directions
  ArmParameters larger = test::randomArm(rng, {3, 3, 2});
  larger.model = ArmModel::Nonlinear;
  checkWorkspace(DynamicArm(larger));
  // the geometrically exact model: its panel storage in the workspace for run-time sizes
  for (ArmParameters* p : {&nonlinear, &vertical, &mixed, &larger}) {
    p->model = ArmModel::GeometricallyExact;
  }
  checkWorkspace(Arm<2, 2>(nonlinear));
  checkWorkspace(DynamicArm(nonlinear));
  checkWorkspace(DynamicArm(vertical));
  checkWorkspace(DynamicArm(mixed));
  checkWorkspace(Arm<3, 3, 0, 1>(mixed));
  checkWorkspace(DynamicArm(larger));
}

TEST_CASE("elastic-joint forward dynamics allocates nothing, fixed sizes and DynamicArm",
          "[realtime][joints]") {
  for (const RotorCoupling coupling : {RotorCoupling::Complete, RotorCoupling::Reduced}) {
    ArmParameters p = deLucaSiciliano1991Arm();
    p.rotorCoupling = coupling;
    JointParameters j;
    j.stiffness = 50.0;
    j.motorInertia = 2e-5;
    j.gearRatio = 50.0;
    j.friction = {1e-5, 1e-3, 0.1};
    for (auto& link : p.links) link.joint = j;
    const ElasticJointArm<Arm<2, 2>> fixed(p);
    ArmData<ElasticJointArm<Arm<2, 2>>> fixedData(fixed);
    const ElasticJointArm<DynamicArm> dynamic(p);
    ArmData<ElasticJointArm<DynamicArm>> dynamicData(dynamic);
    const Eigen::Matrix<double, 8, 1> x = Eigen::Matrix<double, 8, 1>::Constant(0.01);
    const Eigen::VectorXd xDynamic = x;
    const Eigen::Vector2d u(0.001, 0.002);
    const Eigen::VectorXd uDynamic = u;
    double sink = 0.0;
    CHECK(allocationsDuring([&] {
            sink += forwardDynamics(fixed, fixedData, x, x, u) ? fixedData.qdd.sum() : 0.0;
          }) == 0);
    CHECK(allocationsDuring([&] {
            sink += forwardDynamics(dynamic, dynamicData, xDynamic, xDynamic, uDynamic)
                        ? dynamicData.qdd.sum()
                        : 0.0;
          }) == 0);
    CHECK(std::isfinite(sink));
  }
}
