// Peer: Pinocchio's ABA, CRBA and nonLinearEffects on planar chains of 6 and 12 revolute joints
// with the flexible arm's link lengths and masses (N = 6 as the 2x2 flexible arm, N = 12 as
// 3x3). Built only when find_package(pinocchio) succeeds; Pinocchio is never a dependency of
// flexlink.
#include <benchmark/benchmark.h>

#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody/data.hpp>
#include <pinocchio/multibody/model.hpp>

#include "bench_common.hpp"

namespace {

template <int Joints>
struct PlanarChain {
  pinocchio::Model model;
  PlanarChain() {
    pinocchio::JointIndex parent = 0;
    for (int i = 0; i < Joints; ++i) {
      const pinocchio::SE3 placement(Eigen::Matrix3d::Identity(),
                                     Eigen::Vector3d(i == 0 ? 0.0 : 0.5, 0.0, 0.0));
      parent = model.addJoint(parent, pinocchio::JointModelRZ(), placement,
                              "joint" + std::to_string(i + 1));
      const double m = 0.1, l = 0.5;
      const Eigen::Matrix3d rod =
          Eigen::Vector3d(1e-6, m * l * l / 12, m * l * l / 12).asDiagonal();
      model.appendBodyToJoint(parent, pinocchio::Inertia(m, Eigen::Vector3d(0.25, 0.0, 0.0), rod));
    }
    model.gravity.setZero();  // horizontal plane, as the flexible arm
  }
};

using Planar6 = PlanarChain<6>;

template <int Joints>
void BM_Pinocchio_ABA(benchmark::State& s) {
  static const PlanarChain<Joints> chain;
  pinocchio::Data data(chain.model);
  const auto q = flexlink::bench::randomStates<Eigen::VectorXd>(Joints, Joints, 0.0, 1.0, 1);
  const auto v = flexlink::bench::randomStates<Eigen::VectorXd>(Joints, Joints, 0.0, 1.0, 2);
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(Joints, 0.05);
  flexlink::bench::timeLoop(s, q.size(), [&](std::size_t i) {
    benchmark::DoNotOptimize(pinocchio::aba(chain.model, data, q[i], v[i], tau));
  });
}
template <int Joints>
void BM_Pinocchio_CRBA(benchmark::State& s) {
  static const PlanarChain<Joints> chain;
  pinocchio::Data data(chain.model);
  const auto q = flexlink::bench::randomStates<Eigen::VectorXd>(Joints, Joints, 0.0, 1.0, 1);
  flexlink::bench::timeLoop(s, q.size(), [&](std::size_t i) {
    benchmark::DoNotOptimize(pinocchio::crba(chain.model, data, q[i]));
  });
}

void BM_Pinocchio_ABA_Planar6(benchmark::State& s) {
  static const Planar6 chain;
  pinocchio::Data data(chain.model);
  const auto q = flexlink::bench::randomStates<Eigen::VectorXd>(6, 6, 0.0, 1.0, 1);
  const auto v = flexlink::bench::randomStates<Eigen::VectorXd>(6, 6, 0.0, 1.0, 2);
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(6, 0.05);
  flexlink::bench::timeLoop(s, q.size(), [&](std::size_t i) {
    benchmark::DoNotOptimize(pinocchio::aba(chain.model, data, q[i], v[i], tau));
  });
}
void BM_Pinocchio_CRBA_Planar6(benchmark::State& s) {
  static const Planar6 chain;
  pinocchio::Data data(chain.model);
  const auto q = flexlink::bench::randomStates<Eigen::VectorXd>(6, 6, 0.0, 1.0, 1);
  flexlink::bench::timeLoop(s, q.size(), [&](std::size_t i) {
    benchmark::DoNotOptimize(pinocchio::crba(chain.model, data, q[i]));
  });
}
void BM_Pinocchio_NLE_Planar6(benchmark::State& s) {
  static const Planar6 chain;
  pinocchio::Data data(chain.model);
  const auto q = flexlink::bench::randomStates<Eigen::VectorXd>(6, 6, 0.0, 1.0, 1);
  const auto v = flexlink::bench::randomStates<Eigen::VectorXd>(6, 6, 0.0, 1.0, 2);
  flexlink::bench::timeLoop(s, q.size(), [&](std::size_t i) {
    benchmark::DoNotOptimize(pinocchio::nonLinearEffects(chain.model, data, q[i], v[i]));
  });
}

// All three derivatives of forward dynamics (d qdd/dq, d qdd/dv, d qdd/dtau = M^-1), the peer
// of BM_ForwardDynamicsDerivatives_2x2 (also N = 6).
void BM_Pinocchio_ABADerivatives_Planar6(benchmark::State& s) {
  static const Planar6 chain;
  pinocchio::Data data(chain.model);
  const auto q = flexlink::bench::randomStates<Eigen::VectorXd>(6, 6, 0.0, 1.0, 1);
  const auto v = flexlink::bench::randomStates<Eigen::VectorXd>(6, 6, 0.0, 1.0, 2);
  const Eigen::VectorXd tau = Eigen::VectorXd::Constant(6, 0.05);
  flexlink::bench::timeLoop(s, q.size(), [&](std::size_t i) {
    pinocchio::computeABADerivatives(chain.model, data, q[i], v[i], tau);
    benchmark::DoNotOptimize(data.ddq_dq.data());
  });
}

}  // namespace

BENCHMARK(BM_Pinocchio_ABA_Planar6);
BENCHMARK(BM_Pinocchio_ABADerivatives_Planar6);
BENCHMARK(BM_Pinocchio_CRBA_Planar6);
BENCHMARK(BM_Pinocchio_NLE_Planar6);
BENCHMARK_TEMPLATE(BM_Pinocchio_ABA, 12)->Name("BM_Pinocchio_ABA_Planar12");
BENCHMARK_TEMPLATE(BM_Pinocchio_CRBA, 12)->Name("BM_Pinocchio_CRBA_Planar12");
