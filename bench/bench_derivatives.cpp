// Derivatives of the dynamics (derivatives.hpp, rk4_linearization.hpp) on the paper's arm,
// beside the finite differences a user would otherwise take. Same state pools as
// bench_flexlink.cpp (compare with BM_ForwardDynamics_2x2 of the same run).
#include <benchmark/benchmark.h>

#include "bench_common.hpp"
#include "flexlink/arm/derivatives.hpp"
#include "flexlink/simulate/rk4_linearization.hpp"

using namespace flexlink;
using flexlink::bench::randomStates;
using flexlink::bench::timeLoop;

namespace {

using PaperArm = Arm<2, 2>;
using V6 = PaperArm::Vector;

const PaperArm& arm(ArmModel model) {
  static const PaperArm first(deLucaSiciliano1991Arm());
  static const PaperArm nonlinear = [] {
    ArmParameters p = deLucaSiciliano1991Arm();
    p.model = ArmModel::Nonlinear;
    return PaperArm(p);
  }();
  static const PaperArm exact = [] {
    ArmParameters p = deLucaSiciliano1991Arm();
    p.model = ArmModel::GeometricallyExact;
    return PaperArm(p);
  }();
  return model == ArmModel::Nonlinear ? nonlinear
                                      : (model == ArmModel::GeometricallyExact ? exact : first);
}
const std::vector<V6>& qPool() {
  static const auto pool = randomStates<V6>(2, 6, 0.05, 1.0, 1);
  return pool;
}
const std::vector<V6>& qdPool() {
  static const auto pool = randomStates<V6>(2, 6, 0.5, 1.0, 2);
  return pool;
}
const Eigen::Vector2d kTorque(0.1, -0.05);

// BM_ForwardDynamics_2x2 compiled in this unit: the same call can time differently in another
// translation unit (inlining, layout), so the ratios are taken against both.
void BM_ForwardDynamics_2x2_ThisUnit(benchmark::State& s) {
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(
        forwardDynamics(arm(ArmModel::FirstOrder), qPool()[i], qdPool()[i], kTorque));
  });
}

void forwardDerivatives(benchmark::State& s, ArmModel model) {
  ForwardDynamicsDerivatives<PaperArm> d;
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(
        forwardDynamicsDerivatives(arm(model), qPool()[i], qdPool()[i], kTorque, d));
    benchmark::DoNotOptimize(d.dqddDq.data());
  });
}
// with the workspace (dense per-basis blocks), as a controller would call it
void BM_ForwardDynamicsDerivatives_2x2(benchmark::State& s) {
  DerivativesData<PaperArm> data = createDerivativesData(arm(ArmModel::FirstOrder));
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(forwardDynamicsDerivatives(arm(ArmModel::FirstOrder), data, qPool()[i],
                                                        qdPool()[i], kTorque));
    benchmark::DoNotOptimize(data.dqddDq.data());
  });
}
// without it: one pass over the sparse coefficient table
void BM_ForwardDynamicsDerivatives_2x2_Table(benchmark::State& s) {
  forwardDerivatives(s, ArmModel::FirstOrder);
}
void BM_ForwardDynamicsDerivatives_2x2_Nonlinear(benchmark::State& s) {
  forwardDerivatives(s, ArmModel::Nonlinear);
}
void BM_ForwardDynamicsDerivatives_2x2_GeometricallyExact(benchmark::State& s) {
  forwardDerivatives(s, ArmModel::GeometricallyExact);
}
// What a user without derivatives computes: forward differences in q, qd and u (2N + n + 1 =
// 15 calls of forwardDynamics, accurate to about 1e-8 at best).
void BM_ForwardDynamicsDerivatives_2x2_FiniteDifference(benchmark::State& s) {
  const PaperArm& a = arm(ArmModel::FirstOrder);
  Eigen::Matrix<double, 6, 14> J;
  timeLoop(s, 256, [&](std::size_t i) {
    constexpr double h = 1e-7;
    const V6& q = qPool()[i];
    const V6& qd = qdPool()[i];
    const V6 f0 = forwardDynamics(a, q, qd, kTorque);
    for (int k = 0; k < 6; ++k) {
      V6 x = q;
      x(k) += h;
      J.col(k) = (forwardDynamics(a, x, qd, kTorque) - f0) / h;
      x = qd;
      x(k) += h;
      J.col(6 + k) = (forwardDynamics(a, q, x, kTorque) - f0) / h;
    }
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d u = kTorque;
      u(k) += h;
      J.col(12 + k) = (forwardDynamics(a, q, qd, u) - f0) / h;
    }
    benchmark::DoNotOptimize(J.data());
  });
}
void BM_InverseDynamicsDerivatives_2x2(benchmark::State& s) {
  PaperArm::Matrix dq, dqd;
  timeLoop(s, 256, [&](std::size_t i) {
    inverseDynamicsDerivatives(arm(ArmModel::FirstOrder), qPool()[i], qdPool()[i], qdPool()[i], dq,
                               dqd);
    benchmark::DoNotOptimize(dq.data());
    benchmark::DoNotOptimize(dqd.data());
  });
}
void BM_InverseDynamicsDerivatives_2x2_Workspace(benchmark::State& s) {
  DerivativesData<PaperArm> data = createDerivativesData(arm(ArmModel::FirstOrder));
  timeLoop(s, 256, [&](std::size_t i) {
    inverseDynamicsDerivatives(arm(ArmModel::FirstOrder), data, qPool()[i], qdPool()[i],
                               qdPool()[i]);
    benchmark::DoNotOptimize(data.dtauDq.data());
  });
}
void BM_Rk4Linearization_2x2(benchmark::State& s) {
  Rk4Linearization<PaperArm> lin;
  DerivativesData<PaperArm> data = createDerivativesData(arm(ArmModel::FirstOrder));
  timeLoop(s, 256, [&](std::size_t i) {
    benchmark::DoNotOptimize(rk4Linearization(arm(ArmModel::FirstOrder), data, 1e-3, qPool()[i],
                                              qdPool()[i], kTorque, lin));
    benchmark::DoNotOptimize(lin.A.data());
  });
}

}  // namespace

BENCHMARK(BM_ForwardDynamics_2x2_ThisUnit);
BENCHMARK(BM_ForwardDynamicsDerivatives_2x2);
BENCHMARK(BM_ForwardDynamicsDerivatives_2x2_Table);
BENCHMARK(BM_ForwardDynamicsDerivatives_2x2_FiniteDifference);
BENCHMARK(BM_ForwardDynamicsDerivatives_2x2_Nonlinear);
BENCHMARK(BM_ForwardDynamicsDerivatives_2x2_GeometricallyExact);
BENCHMARK(BM_InverseDynamicsDerivatives_2x2);
BENCHMARK(BM_InverseDynamicsDerivatives_2x2_Workspace);
BENCHMARK(BM_Rk4Linearization_2x2);
