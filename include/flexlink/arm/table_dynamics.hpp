/// \file
/// The coefficient table's evaluation (plan::Table) of the first-order model: B(q) as the
/// table's coefficients times the basis at q (eq. 32 generalised, inertia_table.hpp), and
/// h(q, qd) by the Christoffel formula (26) written as h = Bdot qd - 1/2 d(qd^T B qd)/dq,
/// term by term (cost linear in the number of coefficients). Small fixed sizes use the dense
/// form of the table (Traits::denseTable).
#pragma once

#include <Eigen/Core>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/inertia_basis.hpp"

namespace flexlink {
namespace detail {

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
        arm.denseInertiaTable(), basis.values, arm.denseActiveColumns(), arm.denseActiveCount());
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
      for (int t = start[e]; t < start[e + 1]; ++t)
        value += coefficient[t] * basis.values(index[t]);
      B(rows[e], cols[e]) = value;
    }
    for (int col = 0; col < N; ++col) {
      for (int row = col + 1; row < N; ++row) B(row, col) = B(col, row);
    }
  }
}

/// Velocity terms from one pass over the table with a precomputed basis, into `h` (WithBias:
/// h(q, qd) = Bdot qd - 1/2 d(qd^T B qd)/dq, eq. 26) and/or `Bdot` (WithRate). Allocates nothing
/// with a sized scratch.
template <bool WithBias, bool WithRate, class ArmT, class DerivedQ, class DerivedV>
void tableVelocityTerms(const ArmT& arm, const InertiaBasis<ArmT>& basis,
                        const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                        VelocityScratch<ArmT>& s, typename ArmT::Vector& h,
                        typename ArmT::Matrix& Bdot) noexcept {
  using Traits = typename ArmT::Traits;
  const InertiaTable& table = arm.inertiaTable();
  const CallSizes<ArmT> size(arm);
  const int N = size.N, n = size.n, T = size.T, slots = size.slots;
  basisRate(arm, basis, q, qd, s);
  const auto& rates = s.rates;
  auto& weight = s.weight;
  auto& bdotQd = s.bdotQd;
  weight.setZero();
  bdotQd.setZero();
  bool sparsePass = true;  // false when the dense product did bdotQd and weight
  if constexpr (Traits::denseTable && !WithRate) {
    sparsePass = false;
    // Bdot (upper triangle) = C rates; weights of qd^T B qd; gradient weights C^T w
    const typename Traits::PaddedUpperVector bdot = combineColumns(
        arm.denseInertiaTable(), rates, arm.denseActiveColumns(), arm.denseActiveCount());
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
  if constexpr (WithRate) Bdot.setZero(N, N);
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
      bdot += coefficient[t] * rates(index[t]);
      weight(index[t]) += coefficient[t] * w;
    }
    bdotQd(a) += bdot * qd(b);
    if (a != b) bdotQd(b) += bdot * qd(a);
    if constexpr (WithRate) {
      Bdot(a, b) += bdot;
      if (a != b) Bdot(b, a) += bdot;
    }
  }
  if constexpr (WithBias) {
    // d(qd^T B qd)/dq = sum over the basis of weight * d f / dq
    auto& grad = s.grad;
    auto& thetaGrad = s.thetaGrad;  // range adds
    // sum_j weight_{i,j} d_j (for the angle derivatives), and sum_i weight_{i,j} trig_i
    auto& weightedSlope = s.weightedSlope;
    grad.setZero();
    thetaGrad.setZero();
    weightedSlope.setZero();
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
    h = bdotQd - 0.5 * grad;
  }
}

/// h(q, qd) from the table (tableVelocityTerms with a scratch of its own).
template <class ArmT, class DerivedQ, class DerivedV>
void tableBias(const ArmT& arm, const InertiaBasis<ArmT>& basis,
               const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
               typename ArmT::Vector& h) noexcept(ArmT::Traits::fixedSize) {
  VelocityScratch<ArmT> scratch(arm);
  typename ArmT::Matrix unused;
  tableVelocityTerms<true, false>(arm, basis, q, qd, scratch, h, unused);
}

}  // namespace detail
}  // namespace flexlink
