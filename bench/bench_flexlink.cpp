// Microbenchmarks of the real-time evaluation loop and of the simulators (issue: benchmarks).
// Inputs are drawn before timing and cycled; results are kept alive with DoNotOptimize.
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "bench_scaling.hpp"
#include "flexlink/flexlink.hpp"
#include "flexlink/joints/elastic_joint_dynamics.hpp"
#include "flexlink/simulate/cvode.hpp"
#include "flexlink/simulate/paper_runs.hpp"
#include "flexlink/simulate/rk4.hpp"

using namespace flexlink;
using flexlink::bench::definiteStates;
using flexlink::bench::randomStates;
using flexlink::bench::scalingArm;
using flexlink::bench::timeLoop;

namespace {

using PaperArm = Arm<2, 2>;

using V6 = PaperArm::Vector;

const PaperArm& paperArm() {
  static const PaperArm arm(deLucaSiciliano1991Arm());
  return arm;
}
// A workspace of the paper's arm that evaluates by the coefficient table instead of its
// generated kernel (plan::Table; the by-value functions take the automatic plan, the kernel).
ArmData<PaperArm, plan::Table>& paperTable() {
  static ArmData<PaperArm, plan::Table> data = createData<plan::Table>(paperArm());
  return data;
}
// The paper's arm under another model (docs/models.md).
PaperArm paperArmUnder(ArmModel model) {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.model = model;
  return PaperArm(p);
}
const PaperArm& paperArmNonlinear() {
  static const PaperArm arm = paperArmUnder(ArmModel::Nonlinear);
  return arm;
}
const PaperArm& paperArmExact() {
  static const PaperArm arm = paperArmUnder(ArmModel::GeometricallyExact);
  return arm;
}
const TwoLinkExplicitModel& paperExplicit() {
  static const TwoLinkExplicitModel model(paperArm());
  return model;
}
const std::vector<V6>& qPool() {
  static const auto pool = randomStates<V6>(2, 6, 0.05, 1.0, 1);
  return pool;
}
const std::vector<V6>& qdPool() {
  static const auto pool = randomStates<V6>(2, 6, 0.5, 1.0, 2);
  return pool;
}

void BM_Inertia_2x2(benchmark::State& s) {
  timeLoop(s, 256,
           [&](std::size_t i) { benchmark::DoNotOptimize(inertia(paperArm(), qPool()[i])); });
}
void BM_Inertia_2x2_Table(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(inertia(paperArm(), paperTable(), qPool()[i]).data());
  });
}
void BM_Inertia_2x2_Explicit(benchmark::State& s) {
  timeLoop(s, 256,
           [&](std::size_t i) { benchmark::DoNotOptimize(paperExplicit().inertia(qPool()[i])); });
}
void BM_Bias_2x2(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(bias(paperArm(), qPool()[i], qdPool()[i]));
  });
}
void BM_Bias_2x2_Table(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(
        nonlinearEffects(paperArm(), paperTable(), qPool()[i], qdPool()[i]).data());
  });
}
void BM_Bias_2x2_Explicit(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(paperExplicit().bias(qPool()[i], qdPool()[i]));
  });
}
// h from B by central finite-difference Christoffel symbols (a general-purpose numeric route):
// h = sum_k dB/dq_k qd qd_k - 1/2 [qd^T dB/dq_i qd]_i, 2N evaluations of B.
template <class ArmT>
typename ArmT::Vector finiteDifferenceBias(const ArmT& arm, const typename ArmT::Vector& q,
                                           const typename ArmT::Vector& qd) {
  typename ArmT::Vector h = ArmT::Vector::Zero(arm.coordinates());
  for (int k = 0; k < arm.coordinates(); ++k) {
    typename ArmT::Vector qp = q, qm = q;
    qp(k) += 1e-6;
    qm(k) -= 1e-6;
    const typename ArmT::Matrix dB = (inertia(arm, qp) - inertia(arm, qm)) * (0.5e6);
    h.noalias() += (dB * qd) * qd(k);
    h(k) -= 0.5 * qd.dot(dB * qd);
  }
  return h;
}
void BM_Bias_2x2_FiniteDifferenceChristoffel(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(finiteDifferenceBias(paperArm(), qPool()[i], qdPool()[i]));
  });
}
// The floor of any forward dynamics that factorises B: a fixed-size 6x6 LLT and solve.
void BM_EigenLLTSolve_6x6(benchmark::State& s) {
  std::vector<PaperArm::Matrix> pool;
  for (std::size_t i = 0; i < 256; ++i) pool.push_back(inertia(paperArm(), qPool()[i]));
  timeLoop(s, 256, [&](std::size_t i) {
    Eigen::LLT<PaperArm::Matrix> llt(pool[i]);
    benchmark::DoNotOptimize(llt.solve(qdPool()[i]));
  });
}
// A solve of B(q) x = qd over the pool; `solve(A, x)` may overwrite its copy of B.
template <class Solve>
void timeSolve(benchmark::State& s, Solve&& solve) {
  std::vector<PaperArm::Matrix> pool;
  for (std::size_t i = 0; i < 256; ++i) pool.push_back(inertia(paperArm(), qPool()[i]));
  timeLoop(s, 256, [&](std::size_t i) {
    PaperArm::Matrix A = pool[i];
    V6 x = qdPool()[i];
    solve(A, x);
    benchmark::DoNotOptimize(x);
  });
}
// The whole-B L D L^T of core/cholesky.hpp (what the explicit model's forward dynamics uses).
void BM_CholeskySolve_6x6(benchmark::State& s) {
  timeSolve(s, [](PaperArm::Matrix& A, V6& x) { choleskySolveInPlace(A, x); });
}
// The last link's constant block eliminated with its setup-time inverse, then the 3x3 Schur
// complement by cofactors (InertiaFactor, arm/inertia_factor.hpp; forward dynamics of kernel
// arms runs the same steps split around h).
void BM_EliminationSolve_6x6(benchmark::State& s) {
  timeSolve(s, [](PaperArm::Matrix& A, V6& x) { detail::solveInertiaInPlace(paperArm(), A, x); });
}
// Analytic h against the finite-difference Christoffel route on a larger arm (N = 12).
using Arm33 = Arm<3, 3>;
const Arm33& arm33() {
  static const Arm33 arm(scalingArm(3, 3));
  return arm;
}
const std::vector<Arm33::Vector>& q33() {
  static const auto pool = randomStates<Arm33::Vector>(3, 12, 0.05, 1.0, 5);
  return pool;
}
const std::vector<Arm33::Vector>& qd33() {
  static const auto pool = randomStates<Arm33::Vector>(3, 12, 0.5, 1.0, 6);
  return pool;
}
void BM_Bias_3x3(benchmark::State& s) {
  timeLoop(s, 256,
           [&](std::size_t i) { benchmark::DoNotOptimize(bias(arm33(), q33()[i], qd33()[i])); });
}
void BM_Bias_3x3_FiniteDifferenceChristoffel(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(finiteDifferenceBias(arm33(), q33()[i], qd33()[i]));
  });
}
void BM_Coriolis_2x2(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(coriolisMatrix(paperArm(), qPool()[i], qdPool()[i]));
  });
}
// through the derivatives' workspace (derivatives.hpp), as a controller would call it: the
// generated kernel
void BM_Coriolis_2x2_Workspace(benchmark::State& s) {
  DerivativesData<PaperArm> data = createDerivativesData(paperArm());
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(coriolisMatrix(paperArm(), data, qPool()[i], qdPool()[i]).data());
  });
}
// the same from the workspace's dense blocks of the coefficient table (plan::Table)
void BM_Coriolis_2x2_Workspace_Table(benchmark::State& s) {
  DerivativesData<PaperArm, plan::Table> data = createDerivativesData<plan::Table>(paperArm());
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(coriolisMatrix(paperArm(), data, qPool()[i], qdPool()[i]).data());
  });
}
void BM_ForwardDynamics_2x2(benchmark::State& s) {
  const Eigen::Vector2d u(0.1, -0.05);
  s.counters["N"] = 6;
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamics(paperArm(), qPool()[i], qdPool()[i], u));
  });
}
void BM_ForwardDynamics_2x2_Nonlinear(benchmark::State& s) {
  const Eigen::Vector2d u(0.1, -0.05);
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamics(paperArmNonlinear(), qPool()[i], qdPool()[i], u));
  });
}
// The paper's arm with elastic joints (ElasticJointArm<Arm<2, 2>>, 8 coordinates) through its
// workspace: target <= 1.5x BM_ForwardDynamics_2x2 (the rigid-joint arm by value).
void BM_ForwardDynamics_2x2_ElasticJoints(benchmark::State& s) {
  ArmParameters p = deLucaSiciliano1991Arm();
  JointParameters j;
  j.stiffness = 50.0;
  j.motorInertia = 2e-5;
  j.gearRatio = 50.0;
  for (auto& link : p.links) link.joint = j;
  using Elastic = ElasticJointArm<PaperArm>;
  static const Elastic arm(p);
  ArmData<Elastic> data(arm);
  std::vector<Elastic::Vector> x(256), xd(256);
  for (std::size_t i = 0; i < 256; ++i) {
    x[i] << qPool()[i], 50.0 * qPool()[i].head<2>();
    xd[i] << qdPool()[i], 50.0 * qdPool()[i].head<2>();
  }
  const Eigen::Vector2d u(0.002, -0.001);
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamics(arm, data, x[i], xd[i], u));
    benchmark::DoNotOptimize(data.qdd.data());
  });
}
void BM_ForwardDynamics_2x2_GeometricallyExact(benchmark::State& s) {
  const Eigen::Vector2d u(0.1, -0.05);
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamics(paperArmExact(), qPool()[i], qdPool()[i], u));
  });
}
// The quadrature alone: both links' integrals (exact_terms.hpp) with rates, as one forward
// dynamics call of BM_ForwardDynamics_2x2_GeometricallyExact evaluates them (its share).
void BM_ExactLinkSums_2x2(benchmark::State& s) {
  using Scratch = detail::NonlinearWorkspace<PaperArm>::ExactScratch;
  Scratch sums(2);
  const PaperArm& arm = paperArmExact();
  timeLoop(s, 256, [&](std::size_t i) {
    for (int link = 0; link < 2; ++link) {
      const ExactLinkTerms& L = arm.exactTerms(link);
      exactLinkSums<true, true>(L, sums, qPool()[i].segment<2>(L.offset),
                                qdPool()[i].segment<2>(L.offset), qdPool()[i](0),
                                Planar<double>(0.1, 0.2));
      benchmark::DoNotOptimize(sums.F);
    }
  });
}
void BM_ForwardDynamics_2x2_Table(benchmark::State& s) {
  const Eigen::Vector2d u(0.1, -0.05);
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamics(paperArm(), paperTable(), qPool()[i], qdPool()[i], u));
    benchmark::DoNotOptimize(paperTable().qdd.data());
  });
}
void BM_ForwardDynamics_2x2_Explicit(benchmark::State& s) {
  const Eigen::Vector2d u(0.1, -0.05);
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(paperExplicit().forwardDynamics(qPool()[i], qdPool()[i], u));
  });
}
void BM_InverseDynamics_2x2(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(
        inverseDynamics(paperArm(), qPool()[i], qdPool()[i], qdPool()[255 - i]));
  });
}
void BM_TipJacobian_2x2(benchmark::State& s) {
  timeLoop(s, 256,
           [&](std::size_t i) { benchmark::DoNotOptimize(tipJacobian(paperArm(), qPool()[i])); });
}

void BM_ForwardDynamicsDynamic(benchmark::State& s) {
  const int L = static_cast<int>(s.range(0)), M = static_cast<int>(s.range(1));
  const DynamicArm arm(scalingArm(L, M));
  const auto q = definiteStates<Eigen::VectorXd>(arm, 3);
  const auto qd = randomStates<Eigen::VectorXd>(L, arm.coordinates(), 0.2, 1.0, 4);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(L, 0.05);
  s.counters["N"] = arm.coordinates();
  timeLoop(s, q.size(),
           [&](std::size_t i) { benchmark::DoNotOptimize(forwardDynamics(arm, q[i], qd[i], u)); });
}

// The same through an ArmData workspace (createData once): allocation-free for run-time sizes.
template <class Plan = plan::Automatic>
void timeDynamicWorkspace(benchmark::State& s, const DynamicArm& arm) {
  const int L = arm.links();
  const auto q = definiteStates<Eigen::VectorXd>(arm, 3);
  const auto qd = randomStates<Eigen::VectorXd>(L, arm.coordinates(), 0.2, 1.0, 4);
  const Eigen::VectorXd u = Eigen::VectorXd::Constant(L, 0.05);
  ArmData<DynamicArm, Plan> data = createData<Plan>(arm);
  s.counters["N"] = arm.coordinates();
  timeLoop(s, q.size(), [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamics(arm, data, q[i], qd[i], u));
    benchmark::DoNotOptimize(data.qdd.data());
  });
}
void BM_ForwardDynamicsDynamicWorkspace(benchmark::State& s) {
  const int L = static_cast<int>(s.range(0)), M = static_cast<int>(s.range(1));
  timeDynamicWorkspace(s, DynamicArm(scalingArm(L, M)));
}
// The paper's arm as the CLI reads it (run-time sizes), against BM_ForwardDynamics_2x2.
void BM_ForwardDynamics_2x2_DynamicWorkspace(benchmark::State& s) {
  timeDynamicWorkspace(s, DynamicArm(deLucaSiciliano1991Arm()));
}
// The same without the kernel its run-time sizes find at setup (the coefficient table).
void BM_ForwardDynamics_2x2_DynamicWorkspace_Table(benchmark::State& s) {
  timeDynamicWorkspace<plan::Table>(s, DynamicArm(deLucaSiciliano1991Arm()));
}
// The nonlinear model with run-time sizes (allocation-free through the workspace), against
// BM_ForwardDynamics_2x2_Nonlinear.
void BM_ForwardDynamics_2x2_Nonlinear_DynamicWorkspace(benchmark::State& s) {
  ArmParameters p = deLucaSiciliano1991Arm();
  p.model = ArmModel::Nonlinear;
  timeDynamicWorkspace(s, DynamicArm(p));
}

// Simulations: one full 2 s run per iteration.
template <class ArmT, class Simulate>
void timeRuns(benchmark::State& s, Trajectory<ArmT>& out, Simulate&& simulateOnce) {
  for (auto _ : s) {
    simulateOnce();
    benchmark::DoNotOptimize(out.q.back());
  }
  s.counters["rhs_evaluations"] = static_cast<double>(out.stats.rhsEvaluations);
  s.counters["realtime_factor"] = benchmark::Counter(
      out.time.back() * static_cast<double>(s.iterations()), benchmark::Counter::kIsRate);
}

void BM_RK4_PaperRun(benchmark::State& s) {
  const PaperRun run = paperRuns()[4];  // fig9: bang-bang, undamped
  const auto input = run.input();
  Trajectory<PaperArm> out;
  Rk4Options o;
  o.outputStep = 1e-2;
  timeRuns(s, out, [&] { simulateRk4(paperArm(), run.q0, V6::Zero(), input, o, out); });
}
// The same run on run-time sizes (the arm as read from a file): its generated kernel found at
// setup, every stage through the RK4 workspace.
void BM_RK4_PaperRun_DynamicArm(benchmark::State& s) {
  const PaperRun run = paperRuns()[4];
  const auto profile = run.input();
  const DynamicArm arm(deLucaSiciliano1991Arm());
  Eigen::VectorXd u(2);
  const auto input = [&](double t, const Eigen::VectorXd&,
                         const Eigen::VectorXd&) -> const Eigen::VectorXd& {
    u = profile(t);
    return u;
  };
  Trajectory<DynamicArm> out;
  Rk4Options o;
  o.outputStep = 1e-2;
  const Eigen::VectorXd q0 = run.q0;
  timeRuns(s, out, [&] { simulateRk4(arm, q0, Eigen::VectorXd::Zero(6), input, o, out); });
}
// The paper run (fig9) of `arm` by RK4 at the paper's step.
void timePaperRun(benchmark::State& s, const PaperArm& arm) {
  const PaperRun run = paperRuns()[4];
  const auto input = run.input();
  Trajectory<PaperArm> out;
  Rk4Options o;
  o.outputStep = 1e-2;
  timeRuns(s, out, [&] { simulateRk4(arm, run.q0, V6::Zero(), input, o, out); });
}
void BM_RK4_PaperRun_Nonlinear(benchmark::State& s) { timePaperRun(s, paperArmNonlinear()); }
void BM_RK4_PaperRun_GeometricallyExact(benchmark::State& s) { timePaperRun(s, paperArmExact()); }
void BM_CVODE_PaperRun(benchmark::State& s) {
  const PaperRun run = paperRuns()[4];
  const auto input = run.input();
  Trajectory<PaperArm> out;
  CvodeOptions o;
  o.relativeTolerance = 1e-8;
  o.absoluteTolerance = 1e-10;
  o.outputStep = 1e-2;
  timeRuns(s, out, [&] {
    simulateCvode(paperArm(), run.q0, V6::Zero(), input, o, out, input.discontinuities());
  });
}

using StiffArm = Arm<2, 10>;
const StiffArm& stiffArm() {
  static const StiffArm arm = [] {
    ArmParameters p = deLucaSiciliano1991Arm(10);
    p.damping = Damping{{}, Damping::Structural::ModalRatio, 0.02};
    return StiffArm(p);
  }();
  return arm;
}
const TorqueProfile<2>& stiffInput() {
  static const auto input = TorqueProfile<2>::bangBang(Eigen::Vector2d(0.02, 0.02), 0.5, 1.0);
  return input;
}
void BM_RK4_Stiff2x10(benchmark::State& s) {
  Trajectory<StiffArm> out;
  Rk4Options o;
  o.step = 2.5e-5;  // the step it needs to be stable (spectral radius ~8e4 1/s)
  o.outputStep = 1e-2;
  timeRuns(s, out, [&] {
    simulateRk4(stiffArm(), StiffArm::Vector::Zero(), StiffArm::Vector::Zero(), stiffInput(), o,
                out);
  });
}
void BM_CVODE_Stiff2x10(benchmark::State& s) {
  Trajectory<StiffArm> out;
  CvodeOptions o;
  o.relativeTolerance = 1e-6;
  o.absoluteTolerance = 1e-9;
  o.outputStep = 1e-2;
  timeRuns(s, out, [&] {
    simulateCvode(stiffArm(), StiffArm::Vector::Zero(), StiffArm::Vector::Zero(), stiffInput(), o,
                  out, stiffInput().discontinuities());
  });
}

}  // namespace

BENCHMARK(BM_Inertia_2x2);
BENCHMARK(BM_Inertia_2x2_Table);
BENCHMARK(BM_Inertia_2x2_Explicit);
BENCHMARK(BM_Bias_2x2);
BENCHMARK(BM_Bias_2x2_Table);
BENCHMARK(BM_Bias_2x2_Explicit);
BENCHMARK(BM_Bias_2x2_FiniteDifferenceChristoffel);
BENCHMARK(BM_Bias_3x3);
BENCHMARK(BM_Bias_3x3_FiniteDifferenceChristoffel);
BENCHMARK(BM_EigenLLTSolve_6x6);
BENCHMARK(BM_CholeskySolve_6x6);
BENCHMARK(BM_EliminationSolve_6x6);
BENCHMARK(BM_Coriolis_2x2);
BENCHMARK(BM_Coriolis_2x2_Workspace);
BENCHMARK(BM_Coriolis_2x2_Workspace_Table);
BENCHMARK(BM_ForwardDynamics_2x2);
BENCHMARK(BM_ForwardDynamics_2x2_Nonlinear);
BENCHMARK(BM_ForwardDynamics_2x2_GeometricallyExact);
BENCHMARK(BM_ForwardDynamics_2x2_ElasticJoints);
BENCHMARK(BM_ExactLinkSums_2x2);
BENCHMARK(BM_ForwardDynamics_2x2_Table);
BENCHMARK(BM_ForwardDynamics_2x2_Explicit);
BENCHMARK(BM_InverseDynamics_2x2);
BENCHMARK(BM_TipJacobian_2x2);

BENCHMARK(BM_ForwardDynamicsDynamic)->Name("BM_ForwardDynamics_2x2_Dynamic")->Args({2, 2});
BENCHMARK(BM_ForwardDynamicsDynamic)->Name("BM_ForwardDynamics_4x3_Dynamic")->Args({4, 3});
BENCHMARK(BM_ForwardDynamicsDynamic)->Name("BM_ForwardDynamics_6x5_Dynamic")->Args({6, 5});
BENCHMARK(BM_ForwardDynamics_2x2_DynamicWorkspace);
BENCHMARK(BM_ForwardDynamics_2x2_DynamicWorkspace_Table);
BENCHMARK(BM_ForwardDynamics_2x2_Nonlinear_DynamicWorkspace);
BENCHMARK(BM_ForwardDynamicsDynamicWorkspace)
    ->Name("BM_ForwardDynamics_4x3_DynamicWorkspace")
    ->Args({4, 3});
BENCHMARK(BM_ForwardDynamicsDynamicWorkspace)
    ->Name("BM_ForwardDynamics_6x5_DynamicWorkspace")
    ->Args({6, 5});

BENCHMARK(BM_RK4_PaperRun)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RK4_PaperRun_DynamicArm)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RK4_PaperRun_Nonlinear)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RK4_PaperRun_GeometricallyExact)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CVODE_PaperRun)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RK4_Stiff2x10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CVODE_Stiff2x10)->Unit(benchmark::kMillisecond);
