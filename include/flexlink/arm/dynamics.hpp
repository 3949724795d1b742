/// \file
/// Equations of motion B(q) qdd + h(q, qd) + K q + D qd + g(q) = Q u (eq. 25, plus gravity.hpp's
/// g(q) for a vertical-plane arm) over an Arm.
///
/// First-order model: B is evaluated from the coefficient table of inertia_terms.hpp (or the
/// generated kernel); h from the Christoffel symbols of that B (eq. 26) written as
/// h = Bdot qd - 1/2 d(qd^T B qd)/dq, term by term, so its cost is linear in the number of
/// coefficients. Nonlinear model: both by the recursion of nonlinear_dynamics.hpp. All functions
/// here are noexcept and allocate nothing for fixed sizes; sizes are asserted (eigen_assert) for
/// dynamic ones.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/inertia_factor.hpp"
#include "flexlink/arm/nonlinear_dynamics.hpp"
#include "flexlink/core/cholesky.hpp"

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
/// deflection factors d_j, and beta_{i,j} = trig_i d_j. The only trigonometry of a call (arms
/// with a generated kernel use its own angles() instead).
template <class ArmT>
struct InertiaBasis {
  using Traits = typename ArmT::Traits;
  typename Traits::TrigVector trig, trigSlope;  // trigSlope_i = d trig_i / d phi_p(i)
  typename Traits::BasisVector beta;
  int trigSize, slots;

  template <class DerivedQ>
  InertiaBasis(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
    const InertiaTable& table = arm.inertiaTable();
    const CallSizes<ArmT> size(arm);
    const int n = size.n, pairs = size.pairs;
    trigSize = size.T;
    slots = size.slots;
    trig.setZero(trigSize);
    trigSlope.setZero(trigSize);
    beta.resize(table.basisSize);
    trig(0) = 1.0;
    trigSlope(0) = 0.0;
    // e^{i phi_(u,v)} = e^{i phi_(u,v-1)} e^{i theta_v}, phi_(v-1,v) = theta_v
    for (int v = 2; v <= n; ++v) {
      const double cv = std::cos(q(v - 1)), sv = std::sin(q(v - 1));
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
      beta.template head<T>() = trig;
      for (int j = 1; j < slots; ++j) beta.template segment<T>(j * T) = trig * q(n + j - 1);
    } else {
      beta.head(trigSize) = trig;
      for (int j = 1; j < slots; ++j) beta.segment(j * trigSize, trigSize) = trig * q(n + j - 1);
    }
  }
};

/// A x for a fixed-size column-major A as a sum of the scaled columns listed in `active` (the
/// others are zero), in two interleaved accumulators: full-packet FMAs with half the
/// dependency chain of a row-by-row product.
template <class Table, class DerivedX, class Active>
Eigen::Matrix<double, Table::RowsAtCompileTime, 1> combineColumns(
    const Table& A, const Eigen::MatrixBase<DerivedX>& x, const Active& active,
    int count) noexcept {
  using Column = Eigen::Matrix<double, Table::RowsAtCompileTime, 1>;
  Column even = Column::Zero(), odd = Column::Zero();
  int k = 0;
  for (; k + 1 < count; k += 2) {
    even.noalias() += A.col(active(k)) * x(active(k));
    odd.noalias() += A.col(active(k + 1)) * x(active(k + 1));
  }
  if (k < count) even.noalias() += A.col(active(k)) * x(active(k));
  return even + odd;
}

/// A^T x over the active columns of A only (the other entries of the result are 0).
template <class Table, class DerivedX, class Active, class DerivedOut>
void transposedActiveProduct(const Table& A, const Eigen::MatrixBase<DerivedX>& x,
                             const Active& active, int count,
                             Eigen::MatrixBase<DerivedOut>& out) noexcept {
  out.setZero();
  for (int k = 0; k < count; ++k) out(active(k)) = A.col(active(k)).dot(x);
}

template <class ArmT, class DerivedB>
void assembleInertia(const ArmT& arm, const InertiaBasis<ArmT>& basis,
                     Eigen::MatrixBase<DerivedB>& B) noexcept {
  using Traits = typename ArmT::Traits;
  const InertiaTable& table = arm.inertiaTable();
  const int N = arm.coordinates();
  if constexpr (Traits::denseTable) {
    const typename Traits::PaddedUpperVector upper = combineColumns(
        arm.denseInertiaTable(), basis.beta, arm.denseActiveColumns(), arm.denseActiveCount());
    constexpr int NC = Traits::coordinates;
    int k = 0;
    for (int row = 0; row < NC; ++row) {
      for (int col = row; col < NC; ++col, ++k) B(row, col) = B(col, row) = upper(k);
    }
  } else {
    B.derived().setZero(N, N);
    const int* index = table.basisIndex.data();
    const double* coefficient = table.coefficient.data();
    const int* start = table.entryStart.data();
    const int* rows = table.entryRow.data();
    const int* cols = table.entryCol.data();
    const int entries = table.entries();
    for (int e = 0; e < entries; ++e) {
      double value = 0.0;
      for (int t = start[e]; t < start[e + 1]; ++t) value += coefficient[t] * basis.beta(index[t]);
      B(rows[e], cols[e]) = value;
    }
    for (int col = 0; col < N; ++col) {
      for (int row = col + 1; row < N; ++row) B(row, col) = B(col, row);
    }
  }
}

}  // namespace detail

/// Inertia matrix B(q) (eqs. 8-11, 32) into `B` (N x N, symmetric, full).
template <class ArmT, class DerivedQ, class DerivedB>
void inertia(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
             Eigen::MatrixBase<DerivedB>& B) noexcept {
  eigen_assert(q.size() == arm.coordinates());
  if (arm.isNonlinear()) {
    typename ArmT::Vector unused;  // not written: no bias requested
    detail::nonlinearTerms<true, false>(arm, q, q, {}, B, unused);
    return;
  }
  if constexpr (ArmT::Kernel::available) {
    if (arm.usesGeneratedKernel()) {
      double trig[ArmT::Kernel::trigSize];
      ArmT::Kernel::angles(q, trig);
      ArmT::Kernel::inertia(arm.kernelCoefficients().data(), trig, q, B);
      return;
    }
  }
  const detail::InertiaBasis<ArmT> basis(arm, q);
  detail::assembleInertia(arm, basis, B);
}

/// Inertia matrix B(q) (eq. 32), returned by value.
template <class ArmT, class DerivedQ>
typename ArmT::Matrix inertia(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  return B;
}

namespace detail {

/// d/dt of the basis along qd: trig_i' phi_p' d_j + trig_i d_j'.
template <class ArmT, class DerivedQ, class DerivedV>
void basisRate(const ArmT& arm, const InertiaBasis<ArmT>& basis,
               const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
               typename ArmT::Traits::BasisVector& betaRate) noexcept {
  using Traits = typename ArmT::Traits;
  const InertiaTable& table = arm.inertiaTable();
  const CallSizes<ArmT> size(arm);
  const int n = size.n, T = size.T, slots = size.slots;
  typename Traits::ThetaVector rate(n + 1);
  rate(0) = 0.0;
  for (int k = 1; k <= n; ++k) rate(k) = rate(k - 1) + qd(k - 1);
  typename Traits::TrigVector trigRate = Traits::TrigVector::Zero(T);
  for (int p = 0; p < size.pairs; ++p) {
    const double phiRate = rate(table.pairV[static_cast<std::size_t>(p)]) -
                           rate(table.pairU[static_cast<std::size_t>(p)]);
    trigRate(1 + 2 * p) = basis.trigSlope(1 + 2 * p) * phiRate;
    trigRate(2 + 2 * p) = basis.trigSlope(2 + 2 * p) * phiRate;
  }
  constexpr int TC = Traits::TrigVector::SizeAtCompileTime;
  if constexpr (TC != Eigen::Dynamic) {
    betaRate.template head<TC>() = trigRate;
    for (int j = 1; j < slots; ++j) {
      betaRate.template segment<TC>(j * TC) = trigRate * q(n + j - 1) + basis.trig * qd(n + j - 1);
    }
  } else {
    betaRate.head(T) = trigRate;
    for (int j = 1; j < slots; ++j) {
      betaRate.segment(j * T, T) = trigRate * q(n + j - 1) + basis.trig * qd(n + j - 1);
    }
  }
}

/// Velocity terms from one pass over the table with a precomputed basis:
/// `bias` = h(q, qd) = Bdot qd - 1/2 d(qd^T B qd)/dq (eq. 26) and/or `inertiaRate` = Bdot.
template <class ArmT, class DerivedQ, class DerivedV>
void velocityTerms(const ArmT& arm, const InertiaBasis<ArmT>& basis,
                   const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                   typename ArmT::Vector* bias, typename ArmT::Matrix* inertiaRate) noexcept {
  using Traits = typename ArmT::Traits;
  using Vector = typename ArmT::Vector;
  const InertiaTable& table = arm.inertiaTable();
  const CallSizes<ArmT> size(arm);
  const int N = size.N, n = size.n, T = size.T, slots = size.slots;
  typename Traits::BasisVector betaRate(table.basisSize), weight(table.basisSize);
  basisRate(arm, basis, q, qd, betaRate);
  weight.setZero();
  Vector bdotQd = Vector::Zero(N);
  bool weighted = false;  // bdotQd and weight done by the dense product
  if constexpr (Traits::denseTable) {
    if (!inertiaRate) {
      weighted = true;
      // Bdot (upper triangle) = C betaRate; weights of qd^T B qd; gradient weights C^T w
      const typename Traits::PaddedUpperVector bdot = combineColumns(
          arm.denseInertiaTable(), betaRate, arm.denseActiveColumns(), arm.denseActiveCount());
      typename Traits::PaddedUpperVector w = Traits::PaddedUpperVector::Zero();
      constexpr int NC = Traits::coordinates;
      int k = 0;
      for (int a = 0; a < NC; ++a) {
        for (int b = a; b < NC; ++b, ++k) {
          w(k) = (a == b ? 1.0 : 2.0) * qd(a) * qd(b);
          bdotQd(a) += bdot(k) * qd(b);
          if (a != b) bdotQd(b) += bdot(k) * qd(a);
        }
      }
      transposedActiveProduct(arm.denseInertiaTable(), w, arm.denseActiveColumns(),
                              arm.denseActiveCount(), weight);
    }
  }
  const bool sparsePass = !weighted;
  if (inertiaRate) inertiaRate->setZero(N, N);
  const int* index = table.basisIndex.data();
  const double* coefficient = table.coefficient.data();
  for (int e = 0; sparsePass && e < table.entries(); ++e) {
    const int a = table.entryRow[static_cast<std::size_t>(e)],
              b = table.entryCol[static_cast<std::size_t>(e)];
    const int begin = table.entryStart[static_cast<std::size_t>(e)],
              end = table.entryStart[static_cast<std::size_t>(e) + 1];
    const double w = (a == b ? 1.0 : 2.0) * qd(a) * qd(b);  // weight of B_ab in qd^T B qd
    double bdot = 0.0;
    for (int t = begin; t < end; ++t) {
      bdot += coefficient[t] * betaRate(index[t]);
      weight(index[t]) += coefficient[t] * w;
    }
    bdotQd(a) += bdot * qd(b);
    if (a != b) bdotQd(b) += bdot * qd(a);
    if (inertiaRate) {
      (*inertiaRate)(a, b) += bdot;
      if (a != b) (*inertiaRate)(b, a) += bdot;
    }
  }
  if (!bias) return;
  // d(qd^T B qd)/dq = sum over the basis of weight * d beta / dq
  Vector grad = Vector::Zero(N);
  typename Traits::ThetaVector thetaGrad = Traits::ThetaVector::Zero(n + 1);  // range adds
  // sum_j weight_{i,j} d_j (for the angle derivatives), and sum_i weight_{i,j} trig_i
  typename Traits::TrigVector weightedSlope = Traits::TrigVector::Zero(T);
  for (int j = 0; j < slots; ++j) {
    const double dj = j > 0 ? q(n + j - 1) : 1.0;
    double deltaGrad = 0.0;
    for (int i = 0; i < T; ++i) {
      const double g = weight(j * T + i);
      deltaGrad += g * basis.trig(i);
      weightedSlope(i) += g * dj;
    }
    if (j > 0) grad(n + j - 1) += deltaGrad;
  }
  for (int p = 0; p < size.pairs; ++p) {  // d/dtheta_k for k = u+1..v of pair p
    const double value = weightedSlope(1 + 2 * p) * basis.trigSlope(1 + 2 * p) +
                         weightedSlope(2 + 2 * p) * basis.trigSlope(2 + 2 * p);
    thetaGrad(table.pairU[static_cast<std::size_t>(p)]) += value;
    thetaGrad(table.pairV[static_cast<std::size_t>(p)]) -= value;
  }
  double running = 0.0;
  for (int k = 0; k < n; ++k) {
    running += thetaGrad(k);
    grad(k) += running;
  }
  *bias = bdotQd - 0.5 * grad;
}

}  // namespace detail

namespace detail {
/// h(q, qd) of the first-order model (kernel or table).
template <class ArmT, class DerivedQ, class DerivedV>
void firstOrderBias(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                    const Eigen::MatrixBase<DerivedV>& qd, typename ArmT::Vector& h) noexcept {
  if constexpr (ArmT::Kernel::available) {
    if (arm.usesGeneratedKernel()) {
      double trig[ArmT::Kernel::trigSize];
      ArmT::Kernel::angles(q, trig);
      ArmT::Kernel::bias(arm.kernelCoefficients().data(), trig, q, qd, h);
      return;
    }
  }
  const InertiaBasis<ArmT> basis(arm, q);
  velocityTerms(arm, basis, q, qd, &h, nullptr);
}

/// C(q, qd) of the nonlinear model by polarisation of h, which is a quadratic form in qd:
/// h(qd) = Gamma(qd, qd) with Gamma_ijk the Christoffel symbols of B, so
/// C e_j = Gamma(e_j, qd) = (h(qd + e_j) - h(qd - e_j)) / 4, exactly (2N evaluations of h).
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix nonlinearCoriolis(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                        const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  const int N = arm.coordinates();
  typename ArmT::Matrix C(N, N), unused;
  typename ArmT::Vector v = qd, plus(N), minus(N);
  for (int j = 0; j < N; ++j) {
    v(j) = qd(j) + 1.0;
    nonlinearTerms<false, true>(arm, q, v, {}, unused, plus);
    v(j) = qd(j) - 1.0;
    nonlinearTerms<false, true>(arm, q, v, {}, unused, minus);
    v(j) = qd(j);
    C.col(j) = 0.25 * (plus - minus);
  }
  return C;
}
}  // namespace detail

/// h(q, qd): Coriolis and centrifugal terms by the Christoffel formula (26).
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Vector bias(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                           const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  typename ArmT::Vector h(arm.coordinates());
  if (arm.isNonlinear()) {
    typename ArmT::Matrix unused;  // not written: no inertia requested
    detail::nonlinearTerms<false, true>(arm, q, qd, {}, unused, h);
  } else {
    detail::firstOrderBias(arm, q, qd, h);
  }
  return h;
}

namespace detail {
/// Rows: the basis functions beta of inertia_table.hpp; columns 0..N-1: d beta / d q_l,
/// column N: d beta / dt along qd. Row-major, so a term's row is one contiguous load.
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
      const int beta = j * T + i;
      if (i > 0) {  // d/d theta_k = trig_i' d_j for k in [u, v) of the pair
        const int p = (i - 1) / 2;
        for (int k = table.pairU[static_cast<std::size_t>(p)];
             k < table.pairV[static_cast<std::size_t>(p)]; ++k) {
          G(beta, k) = basis.trigSlope(i) * dj;
        }
      }
      if (j > 0) G(beta, n + j - 1) = basis.trig(i);
      G(beta, N) = G.row(beta).head(N).dot(qd);
    }
  }
}
}  // namespace detail

/// Coriolis matrix of the Christoffel symbols, C_ij = sum_k Gamma_ijk qd_k: C qd = h and
/// Bdot - 2 C is skew-symmetric. First-order model: C = (Bdot + X - X^T) / 2 with
/// X = d(B qd)/dq, from one pass over the table: each entry of B gathers its terms' rows of
/// d beta / d(q, t) (detail::basisJacobian), so d B_ab / dq_l and Bdot_ab come out together.
/// Nonlinear model: by polarisation of h.
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix coriolisMatrix(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                     const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  if (arm.isNonlinear()) return detail::nonlinearCoriolis(arm, q, qd);
  using Row =
      Eigen::Matrix<double, 1,
                    ArmT::Traits::coordinates == Eigen::Dynamic ? Eigen::Dynamic
                                                                : ArmT::Traits::coordinates + 1>;
  const int N = arm.coordinates();
  const InertiaTable& table = arm.inertiaTable();
  const detail::InertiaBasis<ArmT> basis(arm, q);
  detail::BasisJacobian<ArmT> G;
  detail::basisJacobian(arm, basis, q, qd, G);
  typename ArmT::Matrix X = ArmT::Matrix::Zero(N, N), C = ArmT::Matrix::Zero(N, N);
  const int* index = table.basisIndex.data();
  const double* coefficient = table.coefficient.data();
  for (int e = 0; e < table.entries(); ++e) {
    const int a = table.entryRow[static_cast<std::size_t>(e)],
              b = table.entryCol[static_cast<std::size_t>(e)];
    Row dB = Row::Zero(N + 1);  // d B_ab / dq_l, l < N, and Bdot_ab
    for (int t = table.entryStart[static_cast<std::size_t>(e)];
         t < table.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
      dB.noalias() += coefficient[t] * G.row(index[t]);
    }
    X.row(a).noalias() += qd(b) * dB.head(N);
    C(a, b) = dB(N);
    if (a != b) {
      X.row(b).noalias() += qd(a) * dB.head(N);
      C(b, a) = dB(N);
    }
  }
  C += X - X.transpose();
  C *= 0.5;
  return C;
}

/// dB/dt along qd (nonlinear model: C + C^T).
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Matrix inertiaRate(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                  const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  if (arm.isNonlinear()) {
    const typename ArmT::Matrix C = detail::nonlinearCoriolis(arm, q, qd);
    typename ArmT::Matrix Bdot = C + C.transpose();
    return Bdot;
  }
  typename ArmT::Matrix Bdot(arm.coordinates(), arm.coordinates());
  const detail::InertiaBasis<ArmT> basis(arm, q);
  detail::velocityTerms(arm, basis, q, qd, nullptr, &Bdot);
  return Bdot;
}

namespace detail {
/// B(q) and h(q, qd) with the trigonometry of one call shared (kernel or table).
template <class ArmT, class DerivedQ, class DerivedV>
void inertiaAndBias(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                    const Eigen::MatrixBase<DerivedV>& qd, typename ArmT::Matrix& B,
                    typename ArmT::Vector& h) noexcept {
  if (arm.isNonlinear()) {
    nonlinearTerms<true, true>(arm, q, qd, {}, B, h);
    return;
  }
  if constexpr (ArmT::Kernel::available) {
    if (arm.usesGeneratedKernel()) {
      double trig[ArmT::Kernel::trigSize];
      ArmT::Kernel::angles(q, trig);
      ArmT::Kernel::inertia(arm.kernelCoefficients().data(), trig, q, B);
      ArmT::Kernel::bias(arm.kernelCoefficients().data(), trig, q, qd, h);
      return;
    }
  }
  const InertiaBasis<ArmT> basis(arm, q);
  assembleInertia(arm, basis, B);
  velocityTerms(arm, basis, q, qd, &h, nullptr);
}
}  // namespace detail

/// K q + D qd: the elastic and dissipative generalised forces.
template <class ArmT, class DerivedQ, class DerivedV>
typename ArmT::Vector elasticAndDampingForces(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                              const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  typename ArmT::Vector f =
      arm.stiffness().cwiseProduct(q) + arm.dampingDiagonal().cwiseProduct(qd);
  return f;
}

namespace detail {
/// Overwrites b with B^-1 b (InertiaFactor: the last link's constant block eliminated for fixed
/// sizes). False, and NaN, if B is not positive definite.
template <class ArmT>
bool solveInertiaInPlace(const ArmT& arm, const typename ArmT::Matrix& B,
                         typename ArmT::Vector& b) noexcept {
  InertiaFactor<ArmT> factor;
  factor.factor(arm, B);
  factor.solveInPlace(arm, b);
  return factor.ok();
}

/// qdd = B^-1 (Q u - h - K q - D qd - g) into `qdd`, leaving B(q) and its factorisation in `B`
/// and `factor` for further solves; false (and qdd all NaN) if B(q) is not positive definite.
/// `basis`, if given, is the first-order model's basis at q (its trigonometry is then reused).
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
EIGEN_ALWAYS_INLINE bool forwardDynamicsInto(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                             const Eigen::MatrixBase<DerivedV>& qd,
                                             const Eigen::MatrixBase<DerivedU>& u,
                                             typename ArmT::Vector& qdd, typename ArmT::Matrix& B,
                                             InertiaFactor<ArmT>& factor,
                                             const InertiaBasis<ArmT>* basis = nullptr) noexcept {
  eigen_assert(u.size() == arm.links());
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  typename ArmT::Vector h(arm.coordinates());
  B.resize(arm.coordinates(), arm.coordinates());
  if (arm.isNonlinear()) {  // one recursion for B, h and gravity (as a base acceleration -g)
    nonlinearTerms<true, true>(arm, q, qd, -arm.gravity(), B, h);
    qdd = -h - elasticAndDampingForces(arm, q, qd);
    qdd.head(arm.links()) += u;
    factor.factor(arm, B);  // not PD only if the Jacobians lose rank
    factor.solveInPlace(arm, qdd);
    return factor.ok();
  }
  const auto generalizedForces = [&] {  // Q u - h - K q - D qd - g
    qdd = -h - elasticAndDampingForces(arm, q, qd);
    qdd.head(arm.links()) += u;
    if (arm.hasGravity()) {
      typename ArmT::Vector g(arm.coordinates());
      generalizedGravity(arm, q, g);
      qdd -= g;
    }
  };
  if constexpr (ArmT::Kernel::available) {
    if (arm.usesGeneratedKernel()) {
      double angles[ArmT::Kernel::trigSize];  // (the basis's trig has the kernel's layout)
      const double* trig = basis ? basis->trig.data() : angles;
      if (!basis) ArmT::Kernel::angles(q, angles);
      ArmT::Kernel::inertia(arm.kernelCoefficients().data(), trig, q, B);
      factor.factor(arm, B);  // B only: its divisions overlap h
      ArmT::Kernel::bias(arm.kernelCoefficients().data(), trig, q, qd, h);
      generalizedForces();
      factor.solveInPlace(arm, qdd);
      return factor.ok();
    }
  }
  if (basis) {
    assembleInertia(arm, *basis, B);
    velocityTerms(arm, *basis, q, qd, &h, nullptr);
  } else {
    inertiaAndBias(arm, q, qd, B, h);
  }
  generalizedForces();
  factor.factor(arm, B);
  factor.solveInPlace(arm, qdd);
  return factor.ok();
}

template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
EIGEN_ALWAYS_INLINE bool forwardDynamicsInto(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                             const Eigen::MatrixBase<DerivedV>& qd,
                                             const Eigen::MatrixBase<DerivedU>& u,
                                             typename ArmT::Vector& qdd) noexcept {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  InertiaFactor<ArmT> factor;
  return forwardDynamicsInto(arm, q, qd, u, qdd, B, factor);
}
}  // namespace detail

/// Forward dynamics qdd = B^-1 (Q u - h - K q - D qd - g), B^-1 by InertiaFactor (the last
/// link's constant block eliminated, then L D L^T or cofactors); all NaN if B(q) is not positive
/// definite (e.g. deflections far outside the first-order model's range; the overload with an
/// output argument returns that as its status), which the integrators report by name.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
typename ArmT::Vector forwardDynamics(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                      const Eigen::MatrixBase<DerivedV>& qd,
                                      const Eigen::MatrixBase<DerivedU>& u) noexcept {
  typename ArmT::Vector qdd(arm.coordinates());
  detail::forwardDynamicsInto(arm, q, qd, u, qdd);
  return qdd;
}

/// Forward dynamics into `qdd`; returns false (qdd all NaN) if B(q) is not positive definite.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
bool forwardDynamics(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                     const Eigen::MatrixBase<DerivedV>& qd, const Eigen::MatrixBase<DerivedU>& u,
                     typename ArmT::Vector& qdd) noexcept {
  qdd.resize(arm.coordinates());
  return detail::forwardDynamicsInto(arm, q, qd, u, qdd);
}

/// True if B(q) is positive definite (its Cholesky factorisation succeeds); noexcept and
/// allocation-free for fixed sizes. The first-order model's B loses definiteness once the
/// deflections are large (docs/models.md); the nonlinear model's is definite by construction.
template <class ArmT, class DerivedQ>
bool inertiaPositiveDefinite(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  if (!B.allFinite()) return false;
  const Eigen::LLT<typename ArmT::Matrix> llt(B);
  return llt.info() == Eigen::Success;
}

namespace detail {
/// The reason appended to an integration failure at a state where B is not positive definite.
template <class ArmT>
const char* indefiniteInertiaReason(const ArmT& arm) noexcept {
  return arm.isNonlinear() ? ": B(q) is singular there (a link Jacobian lost rank)"
                           : ": deflections too large for the first-order model (try model: "
                             "nonlinear)";
}
}  // namespace detail

/// Inverse dynamics: the generalised forces tau = B qdd + h + K q + D qd + g (N entries). The arm
/// follows (q, qd, qdd) under joint torques u = tau_{1..n} only if tau_{n+1..N} = 0.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
typename ArmT::Vector inverseDynamics(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                      const Eigen::MatrixBase<DerivedV>& qd,
                                      const Eigen::MatrixBase<DerivedA>& qdd) noexcept {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates() &&
               qdd.size() == arm.coordinates());
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  typename ArmT::Vector h(arm.coordinates());
  detail::inertiaAndBias(arm, q, qd, B, h);
  typename ArmT::Vector tau = B * qdd + h + elasticAndDampingForces(arm, q, qd);
  if (arm.hasGravity()) {
    typename ArmT::Vector g(arm.coordinates());
    generalizedGravity(arm, q, g);
    tau += g;
  }
  return tau;
}

/// Kinetic energy 1/2 qd^T B(q) qd (eq. 8, to first order in the deflections in B).
template <class ArmT, class DerivedQ, class DerivedV>
double kineticEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                     const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  const typename ArmT::Vector momentum = B * qd;  // named: GCC 12 misreads the temporary
  return 0.5 * qd.dot(momentum);
}

/// Elastic energy 1/2 q^T K q (eq. 13 with eq. 35).
template <class ArmT, class DerivedQ>
double elasticEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept {
  return 0.5 * q.dot(arm.stiffness().cwiseProduct(q));
}

/// Total energy E = 1/2 qd^T B qd + 1/2 q^T K q + U_g(q), conserved by the free undamped model.
template <class ArmT, class DerivedQ, class DerivedV>
double totalEnergy(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                   const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  return kineticEnergy(arm, q, qd) + elasticEnergy(arm, q) + gravitationalEnergy(arm, q);
}

}  // namespace flexlink
