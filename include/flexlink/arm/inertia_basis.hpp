/// \file
/// The basis of the first-order model's coefficient table (inertia_table.hpp) at one q:
/// f_{i,j} = trig_i(q) d_j with trig = (1, cos phi_p, sin phi_p) over the link pairs p and
/// d = (1, delta); its rate along qd and its Jacobian. The only place that decodes the basis.
#pragma once

#include <Eigen/Core>
#include <cmath>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/core/sincos.hpp"

namespace flexlink {

namespace detail {

/// Sizes of an arm as compile-time constants when its type fixes them (loops over them unroll).
template <class ArmT>
struct CallSizes {
  using Traits = typename ArmT::Traits;
  int n, N, pairs, T, slots;
  explicit CallSizes(const ArmT& arm) noexcept
      : n(Traits::links != Eigen::Dynamic ? Traits::links : arm.links()),
        N(Traits::coordinates != Eigen::Dynamic ? Traits::coordinates : arm.coordinates()),
        pairs(n * (n - 1) / 2),
        T(1 + 2 * pairs),
        slots(1 + N - n) {}
};

/// The per-call basis of inertia_table.hpp: trig_i(q), its derivative d trig_i / d phi, the
/// deflection factors d_j, and f_{i,j} = trig_i d_j. The only trigonometry of a call (arms
/// with a generated kernel use its own angles() instead).
template <class ArmT>
struct InertiaBasis {
  using Traits = typename ArmT::Traits;
  typename Traits::TrigVector trig, trigSlope;  // trigSlope_i = d trig_i / d phi_p(i)
  typename Traits::BasisVector values;          // f_{i,j} at index j * trigSize + i
  int trigSize, slots;

  /// Sized for `arm`: compute() then allocates nothing (a workspace's basis).
  explicit InertiaBasis(const ArmT& arm) {
    const CallSizes<ArmT> size(arm);
    trigSize = size.T;
    slots = size.slots;
    trig.resize(trigSize);  // (every entry is written by compute())
    trigSlope.resize(trigSize);
    values.resize(arm.inertiaTable().basisSize);
  }
  /// The basis at q.
  template <class DerivedQ>
  InertiaBasis(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(Traits::fixedSize)
      : InertiaBasis(arm) {
    compute(arm, q);
  }

  /// Overwrites the basis with its value at q (sized for this arm).
  template <class DerivedQ>
  void compute(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
    const CallSizes<ArmT> size(arm);
    const int n = size.n, pairs = size.pairs;
    eigen_assert(trigSize == size.T && slots == size.slots &&
                 values.size() == arm.inertiaTable().basisSize);
    trig(0) = 1.0;
    trigSlope(0) = 0.0;
    // e^{i phi_(u,v)} = e^{i phi_(u,v-1)} e^{i theta_v}, phi_(v-1,v) = theta_v
    for (int v = 2; v <= n; ++v) {
      double cv, sv;
      sinCos(q(v - 1), sv, cv);  // (as the generated kernels: the same trig)
      const int first = InertiaTable::pairIndex(v - 1, v);
      trig(1 + 2 * first) = cv;
      trig(2 + 2 * first) = sv;
      for (int u = 1; u < v - 1; ++u) {
        const int previous = InertiaTable::pairIndex(u, v - 1), p = InertiaTable::pairIndex(u, v);
        const double c = trig(1 + 2 * previous), s = trig(2 + 2 * previous);
        trig(1 + 2 * p) = c * cv - s * sv;
        trig(2 + 2 * p) = s * cv + c * sv;
      }
    }
    for (int p = 0; p < pairs; ++p) {
      trigSlope(1 + 2 * p) = -trig(2 + 2 * p);
      trigSlope(2 + 2 * p) = trig(1 + 2 * p);
    }
    constexpr int T = Traits::TrigVector::SizeAtCompileTime;
    if constexpr (T != Eigen::Dynamic) {  // compile-time segments: unrolled, no peeling
      values.template head<T>() = trig;
      for (int j = 1; j < slots; ++j) values.template segment<T>(j * T) = trig * q(n + j - 1);
    } else {
      values.head(trigSize) = trig;
      for (int j = 1; j < slots; ++j) values.segment(j * trigSize, trigSize) = trig * q(n + j - 1);
    }
  }
};

/// Scratch of the table's velocity terms (coriolis.hpp), sized once for an arm.
template <class ArmT>
struct VelocityScratch {
  using Traits = typename ArmT::Traits;
  typename Traits::BasisVector rates, weight;  // d f / dt; weights of qd^T B qd
  typename Traits::TrigVector trigRate, weightedSlope;
  typename Traits::ThetaVector rate, thetaGrad;  // Theta_k rates; range adds of the gradient
  typename ArmT::Vector bdotQd, grad;            // Bdot qd; d(qd^T B qd)/dq
  explicit VelocityScratch(const ArmT& arm) {    // (every entry read is written first)
    const CallSizes<ArmT> size(arm);
    const int basisSize = arm.inertiaTable().basisSize;
    rates.resize(basisSize);
    weight.resize(basisSize);
    trigRate.resize(size.T);
    weightedSlope.resize(size.T);
    rate.resize(size.n + 1);
    thetaGrad.resize(size.n + 1);
    bdotQd.resize(size.N);
    grad.resize(size.N);
  }
};
/// d/dt of the basis along qd: trig_i' phi_p' d_j + trig_i d_j', into s.rates (s.rate and
/// s.trigRate hold the angle rates).
template <class ArmT, class DerivedQ, class DerivedV>
void basisRate(const ArmT& arm, const InertiaBasis<ArmT>& basis,
               const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
               VelocityScratch<ArmT>& s) noexcept {
  using Traits = typename ArmT::Traits;
  const InertiaTable& table = arm.inertiaTable();
  const CallSizes<ArmT> size(arm);
  const int n = size.n, T = size.T, slots = size.slots;
  auto& rate = s.rate;
  auto& trigRate = s.trigRate;
  auto& rates = s.rates;
  rate(0) = 0.0;
  for (int k = 1; k <= n; ++k) rate(k) = rate(k - 1) + qd(k - 1);
  trigRate(0) = 0.0;
  for (int p = 0; p < size.pairs; ++p) {
    const double phiRate = rate(table.pairV[static_cast<std::size_t>(p)]) -
                           rate(table.pairU[static_cast<std::size_t>(p)]);
    trigRate(1 + 2 * p) = basis.trigSlope(1 + 2 * p) * phiRate;
    trigRate(2 + 2 * p) = basis.trigSlope(2 + 2 * p) * phiRate;
  }
  constexpr int TC = Traits::TrigVector::SizeAtCompileTime;
  if constexpr (TC != Eigen::Dynamic) {
    rates.template head<TC>() = trigRate;
    for (int j = 1; j < slots; ++j) {
      rates.template segment<TC>(j * TC) = trigRate * q(n + j - 1) + basis.trig * qd(n + j - 1);
    }
  } else {
    rates.head(T) = trigRate;
    for (int j = 1; j < slots; ++j) {
      rates.segment(j * T, T) = trigRate * q(n + j - 1) + basis.trig * qd(n + j - 1);
    }
  }
}

/// Rows: the basis functions f of inertia_table.hpp; columns 0..N-1: d f / d q_l,
/// column N: d f / dt along qd. Row-major, so a term's row is one contiguous load.
template <class ArmT>
using BasisJacobian =
    Eigen::Matrix<double, ArmT::Traits::BasisVector::RowsAtCompileTime,
                  ArmT::Traits::coordinates == Eigen::Dynamic ? Eigen::Dynamic
                                                              : ArmT::Traits::coordinates + 1,
                  Eigen::RowMajor>;

template <class ArmT, class DerivedQ, class DerivedV>
void basisJacobian(const ArmT& arm, const InertiaBasis<ArmT>& basis,
                   const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                   BasisJacobian<ArmT>& G) noexcept {
  const InertiaTable& table = arm.inertiaTable();
  const CallSizes<ArmT> size(arm);
  const int n = size.n, N = size.N, T = size.T;
  G.setZero(table.basisSize, N + 1);
  for (int j = 0; j < size.slots; ++j) {
    const double dj = j > 0 ? q(n + j - 1) : 1.0;
    for (int i = 0; i < T; ++i) {
      const int f = j * T + i;
      if (i > 0) {  // d/d theta_k = trig_i' d_j for k in [u, v) of the pair
        const int p = (i - 1) / 2;
        for (int k = table.pairU[static_cast<std::size_t>(p)];
             k < table.pairV[static_cast<std::size_t>(p)]; ++k) {
          G(f, k) = basis.trigSlope(i) * dj;
        }
      }
      if (j > 0) G(f, n + j - 1) = basis.trig(i);
      G(f, N) = G.row(f).head(N).dot(qd);
    }
  }
}

}  // namespace detail

}  // namespace flexlink
