/// \file
/// Partial derivatives of inverse and forward dynamics at any state, for MPC, iLQR and
/// extended Kalman filters (the Jacobians of tau = B qdd + h + K q + D qd + g and of qdd).
///
/// Inverse dynamics (both models):
///   d tau / d qdd = B(q),
///   d tau / d qd  = 2 C(q, qd) + D, since h = Gamma(qd, qd) is quadratic in qd with the
///                   Christoffel symbols Gamma_ijk symmetric in j, k (C_ij = Gamma_ijk qd_k),
///   d tau / d q   = d(B a)/dq + d h/dq + K + dg/dq at a = qdd.
/// First-order model, d tau / d q in closed form from the coefficient table: B is a sum of
/// coefficients times basis functions f = trig_i(phi_p) d_j (inertia_table.hpp), so with
/// h_i = (d_v B qd)_i - 1/2 d_i(qd^T B qd), d_v = qd . d/dq,
///   d h_i / d q_l = sum_j (d_l d_v B_ij) qd_j - 1/2 d_l d_i (qd^T B qd),
/// and every term needs only the gradient and the Hessian of its f (d^2 trig / d phi^2 =
/// -trig, f is linear in the deflections): one pass over the table. Nonlinear model: d tau/dq
/// by forward-mode automatic differentiation of its recursion (exact to rounding), d tau / d qd
/// as above.
/// Forward dynamics (Pinocchio's computeABADerivatives does the same for rigid chains):
///   d qdd / d q = -B^-1 d tau/dq,  d qdd / d qd = -B^-1 d tau/dqd,  d qdd / d u = B^-1 Q.
/// The workspace overloads (DerivativesData) are noexcept and allocate nothing after setup, for
/// both models and any sizes; the others allocate their scratch for run-time sizes and are
/// noexcept for fixed sizes.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <limits>
#include <memory>
#include <type_traits>
#include <unsupported/Eigen/AutoDiff>
#include <utility>
#include <vector>

#include "flexlink/arm/dynamics.hpp"
#include "flexlink/arm/gravity.hpp"

namespace flexlink {

namespace detail {

/// dTauDq -= 1/2 Hessian of qd^T B qd = 1/2 sum over the basis of weight_f Hessian(f),
/// weight_f = qd^T C_f qd. Hessian(f), f = trig_i(phi_p) d_j: -trig_i d_j between
/// the angles of pair p, trig_i' between those angles and delta_j, 0 between deflections.
template <class ArmT, class DerivedQ, class Weight>
void subtractHalfWeightedHessian(const ArmT& arm, const InertiaBasis<ArmT>& basis,
                                 const Eigen::MatrixBase<DerivedQ>& q, const Weight& weight,
                                 typename ArmT::Matrix& dTauDq) noexcept {
  const InertiaTable& table = arm.inertiaTable();
  const CallSizes<ArmT> size(arm);
  const int n = size.n, T = size.T;
  for (int p = 0; p < size.pairs; ++p) {
    const int u = table.pairU[static_cast<std::size_t>(p)],
              v = table.pairV[static_cast<std::size_t>(p)];
    double angleAngle = 0.0;  // d^2 / d theta_k d theta_l, k, l in [u, v)
    for (int j = 0; j < size.slots; ++j) {
      double angleDeflection = 0.0;  // d^2 / d theta_k d delta_j
      for (int i = 1 + 2 * p; i <= 2 + 2 * p; ++i) {
        const double g = weight(j * T + i);
        angleAngle -= g * basis.trig(i) * (j > 0 ? q(n + j - 1) : 1.0);
        angleDeflection += g * basis.trigSlope(i);
      }
      if (j > 0) {
        for (int k = u; k < v; ++k) {
          dTauDq(k, n + j - 1) -= 0.5 * angleDeflection;
          dTauDq(n + j - 1, k) -= 0.5 * angleDeflection;
        }
      }
    }
    for (int k = u; k < v; ++k) {
      for (int l = u; l < v; ++l) dTauDq(k, l) -= 0.5 * angleAngle;
    }
  }
}

/// d tau / d q without K and dg/dq, and the Coriolis parts Bdot + X - X^T of d tau / d qd
/// (X = d(B qd)/dq), of the first-order model in one pass over the coefficient table.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
void firstOrderDynamicsDerivatives(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
    const Eigen::MatrixBase<DerivedA>& qdd, typename ArmT::Matrix& dTauDq,
    typename ArmT::Matrix& dTauDqd) noexcept(ArmT::Traits::fixedSize) {
  using Traits = typename ArmT::Traits;
  using Matrix = typename ArmT::Matrix;
  // Columns 0..n of the angle parts: d/d theta_k as difference arrays over the joints (a term
  // of pair p adds the same value to every theta_k, k in [u_p, v_p)).
  using AngleColumns = Eigen::Matrix<double, Traits::coordinates, Traits::jointPoints>;
  const InertiaTable& table = arm.inertiaTable();
  const CallSizes<ArmT> size(arm);
  const int n = size.n, N = size.N, T = size.T;
  const InertiaBasis<ArmT> basis(arm, q);
  typename Traits::ThetaVector rate(n + 1);  // rate(k) = theta_1' + .. + theta_k'
  rate(0) = 0.0;
  for (int k = 1; k <= n; ++k) rate(k) = rate(k - 1) + qd(k - 1);
  AngleColumns angleTau = AngleColumns::Zero(N, n + 1), angleX = AngleColumns::Zero(N, n + 1);
  Matrix Bdot = Matrix::Zero(N, N), Xq = Matrix::Zero(N, N);
  dTauDq.setZero(N, N);
  typename Traits::BasisVector weight = Traits::BasisVector::Zero(table.basisSize);
  const int* index = table.basisIndex.data();
  const double* coefficient = table.coefficient.data();
  for (int e = 0; e < table.entries(); ++e) {
    const int a = table.entryRow[static_cast<std::size_t>(e)],
              b = table.entryCol[static_cast<std::size_t>(e)];
    const bool offDiagonal = a != b;
    const double w = (offDiagonal ? 2.0 : 1.0) * qd(a) * qd(b);  // weight of B_ab in qd^T B qd
    const int begin = table.entryStart[static_cast<std::size_t>(e)],
              end = table.entryStart[static_cast<std::size_t>(e) + 1];
    double bdot = 0.0;
    for (int t = begin; t < end; ++t) {
      const double c = coefficient[t];
      weight(index[t]) += c * w;
      const int i = index[t] % T, j = index[t] / T;
      const double dj = j > 0 ? q(n + j - 1) : 1.0, vj = j > 0 ? qd(n + j - 1) : 0.0;
      const double trig = basis.trig(i);
      double slopeRate = 0.0;  // (Hessian of f x qd) by delta_j
      // gradient and (Hessian x qd) of f = trig_i d_j by theta_k, k in [u, v), and delta_j
      if (i > 0) {
        const int p = (i - 1) / 2, u = table.pairU[static_cast<std::size_t>(p)],
                  v = table.pairV[static_cast<std::size_t>(p)];
        const double slope = basis.trigSlope(i), phiRate = rate(v) - rate(u);
        const double g = c * slope * dj, s = c * (slope * vj - trig * dj * phiRate);
        const double rowA = qdd(b) * g + qd(b) * s, xA = qd(b) * g;
        angleTau(a, u) += rowA;
        angleTau(a, v) -= rowA;
        angleX(a, u) += xA;
        angleX(a, v) -= xA;
        if (offDiagonal) {
          const double rowB = qdd(a) * g + qd(a) * s, xB = qd(a) * g;
          angleTau(b, u) += rowB;
          angleTau(b, v) -= rowB;
          angleX(b, u) += xB;
          angleX(b, v) -= xB;
        }
        bdot += g * phiRate;
        slopeRate = slope * phiRate;
      }
      if (j > 0) {
        const int col = n + j - 1;
        const double g = c * trig, s = c * slopeRate;
        dTauDq(a, col) += qdd(b) * g + qd(b) * s;
        Xq(a, col) += qd(b) * g;
        if (offDiagonal) {
          dTauDq(b, col) += qdd(a) * g + qd(a) * s;
          Xq(b, col) += qd(a) * g;
        }
        bdot += g * vj;
      }
    }
    Bdot(a, b) += bdot;
    if (offDiagonal) Bdot(b, a) += bdot;
  }
  for (int r = 0; r < N; ++r) {
    double runningTau = 0.0, runningX = 0.0;
    for (int k = 0; k < n; ++k) {
      runningTau += angleTau(r, k);
      runningX += angleX(r, k);
      dTauDq(r, k) = runningTau;
      Xq(r, k) = runningX;
    }
  }
  subtractHalfWeightedHessian(arm, basis, q, weight, dTauDq);
  dTauDqd = Bdot + Xq - Xq.transpose();
}

/// Storage of the nonlinear model's derivatives: the recursion on forward-mode differentiation
/// scalars (Eigen's AutoDiffScalar) of Width directions (all of them for fixed sizes up to 24
/// coordinates, else passes of 8), and the vectors of the polarisation of h
/// (nonlinearCoriolisInto).
template <class ArmT>
struct NonlinearDerivativeScratch {
  static constexpr int NC = ArmT::Traits::coordinates;
  static constexpr int Width = NC != Eigen::Dynamic && NC <= 24 ? NC : 8;
  using Dual = Eigen::AutoDiffScalar<Eigen::Matrix<double, Width, 1>>;
  using DualVector = Eigen::Matrix<Dual, NC, 1>;

  explicit NonlinearDerivativeScratch(const ArmT& arm)
      : x(arm.coordinates()),
        tau(arm.coordinates()),
        Ba(arm.coordinates()),
        dual(arm),
        recursion(arm),
        v(arm.coordinates()),
        plus(arm.coordinates()),
        minus(arm.coordinates()) {}

  DualVector x, tau, Ba;                 ///< q seeded with directions; tau; B qdd
  NonlinearWorkspace<ArmT, Dual> dual;   ///< the recursion's storage on dual numbers
  NonlinearWorkspace<ArmT> recursion;    ///< ... and on doubles (the polarisation of h)
  typename ArmT::Vector v, plus, minus;  ///< qd +- e_j and h there
};

/// d tau / d q without K of the nonlinear model, exact: the recursion of nonlinear_dynamics.hpp
/// run on the dual numbers of `scratch` seeded with the unit directions of q, so that
/// B(q) qdd + h(q, qd) + g(q) carries its gradient (allocates nothing).
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
void nonlinearTauGradient(const ArmT& arm, NonlinearDerivativeScratch<ArmT>& scratch,
                          const Eigen::MatrixBase<DerivedQ>& q,
                          const Eigen::MatrixBase<DerivedV>& qd,
                          const Eigen::MatrixBase<DerivedA>& qdd,
                          typename ArmT::Matrix& dTauDq) noexcept {
  using Scratch = NonlinearDerivativeScratch<ArmT>;
  using Dual = typename Scratch::Dual;
  constexpr int Width = Scratch::Width;
  const int N = arm.coordinates();
  eigen_assert(dTauDq.rows() == N && dTauDq.cols() == N);
  auto& x = scratch.x;
  for (int first = 0; first < N; first += Width) {
    const int count = std::min(Width, N - first);
    for (int k = 0; k < N; ++k) {
      x(k).value() = q(k);
      x(k).derivatives().setZero();
      if (k >= first && k < first + count) x(k).derivatives()(k - first) = 1.0;
    }
    nonlinearTermsInto<true, true>(
        arm, scratch.dual, x, qd, -arm.gravity(),
        InertiaTimes<typename Scratch::DualVector, DerivedA>{scratch.Ba, qdd}, scratch.tau);
    for (int i = 0; i < N; ++i) {
      const Dual row = scratch.tau(i) + scratch.Ba(i);
      dTauDq.row(i).segment(first, count) = row.derivatives().head(count).transpose();
    }
  }
}

/// d tau / d q and d tau / d qd of the nonlinear model (with K and D) on `scratch`.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
void nonlinearInverseDerivatives(const ArmT& arm, NonlinearDerivativeScratch<ArmT>& scratch,
                                 const Eigen::MatrixBase<DerivedQ>& q,
                                 const Eigen::MatrixBase<DerivedV>& qd,
                                 const Eigen::MatrixBase<DerivedA>& qdd,
                                 typename ArmT::Matrix& dTauDq,
                                 typename ArmT::Matrix& dTauDqd) noexcept {
  nonlinearTauGradient(arm, scratch, q, qd, qdd, dTauDq);
  nonlinearCoriolisInto(arm, scratch.recursion, q, qd, scratch.v, scratch.plus, scratch.minus,
                        dTauDqd);
  dTauDqd *= 2.0;
  dTauDq.diagonal() += arm.stiffness();
  dTauDqd.diagonal() += arm.dampingDiagonal();
}

}  // namespace detail

/// d tau / d q and d tau / d qd of inverse dynamics at (q, qd, qdd) (d tau / d qdd is B(q)).
template <class ArmT, class DerivedQ, class DerivedV, class DerivedA>
void inverseDynamicsDerivatives(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                const Eigen::MatrixBase<DerivedV>& qd,
                                const Eigen::MatrixBase<DerivedA>& qdd,
                                typename ArmT::Matrix& dTauDq,
                                typename ArmT::Matrix& dTauDqd) noexcept(ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates() &&
               qdd.size() == arm.coordinates());
  const int N = arm.coordinates();
  dTauDq.resize(N, N);
  dTauDqd.resize(N, N);
  if (arm.usesRecursion()) {
    detail::NonlinearDerivativeScratch<ArmT> scratch(arm);
    detail::nonlinearInverseDerivatives(arm, scratch, q, qd, qdd, dTauDq, dTauDqd);
    return;
  }
  detail::firstOrderDynamicsDerivatives(arm, q, qd, qdd, dTauDq, dTauDqd);
  if (arm.hasGravity()) dTauDq += gravityStiffness(arm, q);
  dTauDq.diagonal() += arm.stiffness();
  dTauDqd.diagonal() += arm.dampingDiagonal();
}

/// Workspace of the derivatives (Pinocchio's Data, crocoddyl's createData): an ArmData (B, h,
/// the factorisation of B and qdd of the last call, evaluated by `Plan`) plus the first-order
/// model's coefficients as one dense block per basis function, C_f (B = sum_f f(q) C_f), for
/// the basis functions that vary with q and have a nonzero block (5 of 15 for the paper's arm),
/// side by side in an N x (N * active) matrix built at setup, and the results of the last call.
/// With it the derivatives are dense column operations: Y(x) = [C_f x] for x = qdd and qd,
/// d(B qdd)/dq = Y(qdd) df/dq, and so on; without it (the overloads above) one pass over the
/// sparse table. Nonlinear arms keep the dual numbers' recursion storage instead. After setup the
/// calls through it allocate nothing, also for DynamicArm.
template <class ArmT, class Plan = plan::Automatic>
struct DerivativesData : ArmData<ArmT, Plan> {
  using Traits = typename ArmT::Traits;
  using Vector = typename ArmT::Vector;
  using Matrix = typename ArmT::Matrix;
  static constexpr int NC = Traits::coordinates;
  /// The type the algorithm views the blocks as (N fixed when the arm's is, so each block is a
  /// fixed-size matrix with a compile-time stride; the storage is on the heap: inline, the
  /// blocks of a 3x5 arm would be 290 KB).
  using BlockRow = Eigen::Matrix<double, NC, Eigen::Dynamic>;
  /// [-d tau/dq, -d tau/dqd, Q]^T, the right-hand sides of one solve with B
  using SolveColumns =
      Eigen::Matrix<double, NC == Eigen::Dynamic ? Eigen::Dynamic : 2 * NC + Traits::links, NC>;
  /// the angle parts of a derivative as difference arrays over the joints
  using AngleColumns = Eigen::Matrix<double, NC, Traits::jointPoints>;

  explicit DerivativesData(const ArmT& arm) : ArmData<ArmT, Plan>(arm) {
    const int n = arm.links(), N = arm.coordinates();
    dtauDq.setZero(N, N);
    dtauDqd.setZero(N, N);
    dqddDq.setZero(N, N);
    dqddDqd.setZero(N, N);
    dqddDu.setZero(N, n);
    C.setZero(N, N);
    inverse.setZero(N, N);
    rhs.setZero(2 * N + n, N);
    if (arm.usesRecursion()) {
      nonlinearDerivatives = std::make_unique<detail::NonlinearDerivativeScratch<ArmT>>(arm);
      return;
    }
    rate.setZero(n + 1);
    angleTau.setZero(N, n + 1);
    angleX.setZero(N, n + 1);
    X.setZero(N, N);
    Bdot.setZero(N, N);
    yv.setZero(N);
    ya.setZero(N);
    column.setZero(N);
    prefixTau.setZero(N);
    prefixX.setZero(N);
    const InertiaTable& table = arm.inertiaTable();
    Eigen::MatrixXd all = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(N) * table.basisSize, N);
    for (int e = 0; e < table.entries(); ++e) {
      const int a = table.entryRow[static_cast<std::size_t>(e)],
                b = table.entryCol[static_cast<std::size_t>(e)];
      for (int t = table.entryStart[static_cast<std::size_t>(e)];
           t < table.entryStart[static_cast<std::size_t>(e) + 1]; ++t) {
        const int row = table.basisIndex[static_cast<std::size_t>(t)] * N;
        all(row + a, b) += table.coefficient[static_cast<std::size_t>(t)];
        if (a != b) all(row + b, a) += table.coefficient[static_cast<std::size_t>(t)];
      }
    }
    std::vector<int> kept;
    for (int f = 1; f < table.basisSize; ++f) {  // (f_0 = 1 is constant)
      if (!all.middleRows(static_cast<Eigen::Index>(f) * N, N).isZero(0.0)) kept.push_back(f);
    }
    const int count = static_cast<int>(kept.size());
    active = Eigen::Map<const Eigen::VectorXi>(kept.data(), count);
    activeParts.setZero(4, count);
    for (int k = 0; k < count; ++k) {
      const int f = active(k), i = f % table.trigSize, j = f / table.trigSize;
      activeParts(0, k) = i;
      activeParts(1, k) = j;
      if (i > 0) {
        activeParts(2, k) = table.pairU[static_cast<std::size_t>((i - 1) / 2)];
        activeParts(3, k) = table.pairV[static_cast<std::size_t>((i - 1) / 2)];
      }
    }
    blocks.resize(N, static_cast<Eigen::Index>(N) * count);
    for (int k = 0; k < count; ++k) {
      blocks.middleCols(static_cast<Eigen::Index>(k) * N, N) =
          all.middleRows(static_cast<Eigen::Index>(kept[static_cast<std::size_t>(k)]) * N, N);
    }
    weight.setZero(table.basisSize);
  }

  // results of the last call (qdd, B, h and the factorisation of B: ArmData's)
  Matrix dtauDq, dtauDqd;             ///< of inverse dynamics
  Matrix dqddDq, dqddDqd;             ///< of forward dynamics
  Matrix C;                           ///< coriolisMatrix(arm, data, q, qd)
  typename ArmT::InputMatrix dqddDu;  ///< B^-1 Q
  // setup, on the heap (allocated here only)
  Eigen::VectorXi active;  ///< the basis functions kept (index into the basis)
  /// of active(k): its trigonometric index i, deflection slot j and, for i > 0, the joints
  /// (u, v) of its angle phi_(u,v) (f = j T + i; decoded at setup)
  Eigen::Matrix<int, 4, Eigen::Dynamic> activeParts;
  Eigen::MatrixXd blocks;  ///< C_f of active(k) in columns [k N, k N + N)
  Eigen::VectorXd weight;  ///< qd^T C_f qd over the whole basis (0 off the active ones)
  // scratch, sized here
  Matrix inverse;                     ///< B^-1 (small fixed sizes)
  SolveColumns rhs;                   ///< the solve's right-hand sides (other sizes)
  typename Traits::ThetaVector rate;  ///< rate(k) = theta_1' + .. + theta_k'
  AngleColumns angleTau, angleX;      ///< angle parts of d tau/dq and of X = d(B qd)/dq
  Matrix X, Bdot;                     ///< d(B qd)/dq and dB/dt
  Vector yv, ya, column;              ///< C_f qd, C_f qdd, one angle column
  Vector prefixTau, prefixX;          ///< running sums over the difference arrays
  /// the nonlinear model's scratch, for nonlinear arms (on the heap: the dual numbers' recursion
  /// storage of a 3x5 arm is about 60 KB)
  std::unique_ptr<detail::NonlinearDerivativeScratch<ArmT>> nonlinearDerivatives;

  /// *nonlinearDerivatives; the data must have been made for a nonlinear arm.
  detail::NonlinearDerivativeScratch<ArmT>& nonlinearScratch() noexcept {
    eigen_assert(nonlinearDerivatives && "DerivativesData made for this arm");
    return *nonlinearDerivatives;
  }
};

/// The workspace of `arm`'s derivatives, with forward dynamics by `Plan`.
template <class Plan = plan::Automatic, class ArmT>
DerivativesData<ArmT, Plan> createDerivativesData(const ArmT& arm) {
  return DerivativesData<ArmT, Plan>(arm);
}

namespace detail {
/// firstOrderDynamicsDerivatives with the dense blocks of `data` (same results to rounding);
/// without WithTauDq only the Coriolis matrix data.C = (Bdot + X - X^T) / 2 (qdd unread).
/// data.basis must hold the basis at q.
template <bool WithTauDq = true, class ArmT, class Plan, class DerivedQ, class DerivedV,
          class DerivedA>
void firstOrderDynamicsDerivatives(const ArmT& arm, DerivativesData<ArmT, Plan>& data,
                                   const Eigen::MatrixBase<DerivedQ>& q,
                                   const Eigen::MatrixBase<DerivedV>& qd,
                                   const Eigen::MatrixBase<DerivedA>& qdd) noexcept {
  using Data = DerivativesData<ArmT, Plan>;
  constexpr int NC = ArmT::Traits::coordinates;
  const InertiaBasis<ArmT>& basis = data.basis;
  const CallSizes<ArmT> size(arm);
  const int n = size.n, N = size.N;
  const int count = static_cast<int>(data.active.size());
  auto& rate = data.rate;
  rate(0) = 0.0;
  for (int k = 1; k <= n; ++k) rate(k) = rate(k - 1) + qd(k - 1);
  const Eigen::Map<const typename Data::BlockRow> blocks(data.blocks.data(), N, data.blocks.cols());
  auto& dTauDq = data.dtauDq;
  // Fixed sizes work in locals, which the compiler can keep in registers; the workspace's members
  // it must store back (paper's arm, callgrind: C 1241 instructions per call with the members,
  // 1030 with locals). Run-time sizes work in the workspace.
  constexpr bool local = NC != Eigen::Dynamic;
  typename Data::AngleColumns localAngleTau, localAngleX;
  typename Data::Matrix localX, localBdot;
  typename Data::Vector localYv, localYa, localColumn;
  auto& angleTau = local ? localAngleTau : data.angleTau;
  auto& angleX = local ? localAngleX : data.angleX;
  auto& X = local ? localX : data.X;
  auto& Bdot = local ? localBdot : data.Bdot;
  auto& yv = local ? localYv : data.yv;
  auto& ya = local ? localYa : data.ya;
  auto& column = local ? localColumn : data.column;
  angleX.setZero();
  X.rightCols(N - n).setZero();  // (the angle columns are written from angleX below)
  if (count == 0) Bdot.setZero();
  if constexpr (WithTauDq) {
    angleTau.setZero();
    dTauDq.setZero();
  }
  for (int k = 0; k < count; ++k) {
    const int i = data.activeParts(0, k), j = data.activeParts(1, k);
    const auto block = blocks.template middleCols<NC>(static_cast<Eigen::Index>(k) * N, N);
    yv.noalias() = block * qd;  // C_f qd
    if constexpr (WithTauDq) {
      ya.noalias() = block * qdd;  // C_f qdd
      data.weight(data.active(k)) = yv.dot(qd);
    }
    const double dj = j > 0 ? q(n + j - 1) : 1.0, vj = j > 0 ? qd(n + j - 1) : 0.0;
    const double trig = basis.trig(i);
    double fRate = trig * vj;  // d f / dt
    if (i > 0) {  // d/d theta_k, k in [u, v): gradient slope d_j, (Hessian qd) as below
      const int u = data.activeParts(2, k), v = data.activeParts(3, k);
      const double slope = basis.trigSlope(i), phiRate = rate(v) - rate(u);
      angleX.col(u) += (slope * dj) * yv;
      angleX.col(v) -= (slope * dj) * yv;
      fRate += slope * dj * phiRate;
      if constexpr (WithTauDq) {
        column = (slope * dj) * ya + (slope * vj - trig * dj * phiRate) * yv;
        angleTau.col(u) += column;
        angleTau.col(v) -= column;
        if (j > 0) dTauDq.col(n + j - 1).noalias() += (slope * phiRate) * yv;
      }
    }
    if (j > 0) {  // d/d delta_j: gradient trig_i
      if constexpr (WithTauDq) dTauDq.col(n + j - 1).noalias() += trig * ya;
      X.col(n + j - 1).noalias() += trig * yv;
    }
    if (k == 0) {
      Bdot.noalias() = fRate * block;
    } else {
      Bdot.noalias() += fRate * block;
    }
  }
  auto &prefixTau = data.prefixTau, &prefixX = data.prefixX;
  prefixX.setZero();
  for (int k = 0; k < n; ++k) {
    prefixX += angleX.col(k);
    X.col(k) = prefixX;
  }
  if constexpr (WithTauDq) {
    prefixTau.setZero();
    for (int k = 0; k < n; ++k) {
      prefixTau += angleTau.col(k);
      dTauDq.col(k) = prefixTau;
    }
    subtractHalfWeightedHessian(arm, basis, q, data.weight, dTauDq);
    data.dtauDqd = Bdot + X - X.transpose();
  } else {
    data.C = 0.5 * (Bdot + X - X.transpose());
  }
}

/// d tau / d q and d tau / d qd of the first-order model into data.dtauDq, data.dtauDqd
/// (data.basis at q).
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedA>
void firstOrderInverseDerivatives(const ArmT& arm, DerivativesData<ArmT, Plan>& data,
                                  const Eigen::MatrixBase<DerivedQ>& q,
                                  const Eigen::MatrixBase<DerivedV>& qd,
                                  const Eigen::MatrixBase<DerivedA>& qdd) noexcept {
  firstOrderDynamicsDerivatives(arm, data, q, qd, qdd);
  if (arm.hasGravity()) {
    data.moments.compute(arm, q);
    addFirstOrderGravityStiffness(arm, data.moments, data.dtauDq);
  }
  data.dtauDq.diagonal() += arm.stiffness();
  data.dtauDqd.diagonal() += arm.dampingDiagonal();
}
}  // namespace detail

/// d tau / d q and d tau / d qd into data.dtauDq, data.dtauDqd. Allocates nothing (both
/// models, fixed and run-time sizes).
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedA>
void inverseDynamicsDerivatives(const ArmT& arm, DerivativesData<ArmT, Plan>& data,
                                const Eigen::MatrixBase<DerivedQ>& q,
                                const Eigen::MatrixBase<DerivedV>& qd,
                                const Eigen::MatrixBase<DerivedA>& qdd) noexcept {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates() &&
               qdd.size() == arm.coordinates());
  if (arm.usesRecursion()) {
    detail::nonlinearInverseDerivatives(arm, data.nonlinearScratch(), q, qd, qdd, data.dtauDq,
                                        data.dtauDqd);
    return;
  }
  data.basis.compute(arm, q);
  detail::firstOrderInverseDerivatives(arm, data, q, qd, qdd);
}

/// The Coriolis matrix of the Christoffel symbols (as coriolisMatrix(arm, q, qd)) into data.C:
/// by the generated kernel where the automatic plan evaluates by one (or Plan is plan::Kernel),
/// else from the workspace's blocks: C = (Bdot + X - X^T) / 2 = (d tau / d qd - D) / 2.
template <class ArmT, class Plan, class DerivedQ, class DerivedV>
const typename ArmT::Matrix& coriolisMatrix(const ArmT& arm, DerivativesData<ArmT, Plan>& data,
                                            const Eigen::MatrixBase<DerivedQ>& q,
                                            const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  if (arm.usesRecursion()) {
    auto& s = data.nonlinearScratch();
    detail::nonlinearCoriolisInto(arm, s.recursion, q, qd, s.v, s.plus, s.minus, data.C);
    return data.C;
  }
  if constexpr (std::is_same_v<Plan, plan::Automatic> || std::is_same_v<Plan, plan::Kernel>) {
    if (detail::kernelCoriolis(arm, q, qd, data.C)) return data.C;
  }
  data.basis.compute(arm, q);
  detail::firstOrderDynamicsDerivatives<false>(arm, data, q, qd, qd);
  return data.C;
}

/// Forward dynamics and its derivatives at (q, qd, u).
template <class ArmT>
struct ForwardDynamicsDerivatives {
  typename ArmT::Vector qdd;          ///< B^-1 (Q u - h - K q - D qd - g)
  typename ArmT::Matrix dqddDq;       ///< d qdd / d q
  typename ArmT::Matrix dqddDqd;      ///< d qdd / d qd
  typename ArmT::InputMatrix dqddDu;  ///< d qdd / d u = B^-1 Q
};

namespace detail {
/// qdd (into work.qdd) and its derivatives from the derivatives of inverse dynamics
/// (`tauDerivatives(qdd)` fills d tau/dq, d tau/dqd; work.basis holds the first-order basis at
/// q): one factorisation of B for qdd and all 2N + n right-hand sides (`inverse`, `rhs`:
/// scratch).
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedU,
          class SolveColumns, class TauDerivatives>
bool forwardDerivativesFrom(const ArmT& arm, ArmData<ArmT, Plan>& work,
                            const Eigen::MatrixBase<DerivedQ>& q,
                            const Eigen::MatrixBase<DerivedV>& qd,
                            const Eigen::MatrixBase<DerivedU>& u, typename ArmT::Matrix& dqddDq,
                            typename ArmT::Matrix& dqddDqd, typename ArmT::InputMatrix& dqddDu,
                            typename ArmT::Matrix& inverse, SolveColumns& rhs,
                            TauDerivatives&& tauDerivatives) noexcept {
  constexpr int NC = ArmT::Traits::coordinates;
  const int n = arm.links(), N = arm.coordinates();
  eigen_assert(q.size() == N && qd.size() == N && u.size() == n);
  eigen_assert(dqddDq.rows() == N && dqddDqd.rows() == N && dqddDu.rows() == N);
  const InertiaBasis<ArmT>* basis = nullptr;  // (first-order model)
  if (!arm.usesRecursion()) {
    work.basis.compute(arm, q);
    basis = &work.basis;
  }
  if (!detail::forwardDynamicsInto(arm, q, qd, u, work, basis)) {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    dqddDq.setConstant(nan);
    dqddDqd.setConstant(nan);
    dqddDu.setConstant(nan);
    return false;
  }
  const InertiaFactor<ArmT>& factor = work.factor;
  const auto [dTauDq, dTauDqd] = tauDerivatives(work.qdd);
  if constexpr (NC != Eigen::Dynamic && NC <= 8) {  // small: B^-1 once, then three products
    factor.inverse(arm, inverse);
    dqddDq.noalias() = -inverse * dTauDq;
    dqddDqd.noalias() = -inverse * dTauDqd;
    dqddDu.noalias() = inverse * arm.inputMatrix();
  } else {  // [-d tau/dq, -d tau/dqd, Q]^T, solved with B (vectorised across the columns)
    rhs.topRows(N) = -dTauDq.transpose();
    rhs.middleRows(N, N) = -dTauDqd.transpose();
    rhs.bottomRows(n) = arm.inputMatrix().transpose();
    factor.solveTransposedInPlace(arm, rhs);
    dqddDq = rhs.topRows(N).transpose();
    dqddDqd = rhs.middleRows(N, N).transpose();
    dqddDu = rhs.bottomRows(n).transpose();
  }
  return true;
}
}  // namespace detail

/// Fills `out`; returns false (everything NaN) if B(q) is not positive definite.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
bool forwardDynamicsDerivatives(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
    const Eigen::MatrixBase<DerivedU>& u,
    ForwardDynamicsDerivatives<ArmT>& out) noexcept(ArmT::Traits::fixedSize) {
  const int n = arm.links(), N = arm.coordinates();
  ArmData<ArmT> work(arm);
  typename ArmT::Matrix dTauDq(N, N), dTauDqd(N, N), inverse(N, N);
  typename DerivativesData<ArmT>::SolveColumns rhs(2 * N + n, N);
  out.dqddDq.resize(N, N);
  out.dqddDqd.resize(N, N);
  out.dqddDu.resize(N, n);
  const bool ok = detail::forwardDerivativesFrom(
      arm, work, q, qd, u, out.dqddDq, out.dqddDqd, out.dqddDu, inverse, rhs,
      [&](const typename ArmT::Vector& qdd) {
        inverseDynamicsDerivatives(arm, q, qd, qdd, dTauDq, dTauDqd);
        return std::pair<const typename ArmT::Matrix&, const typename ArmT::Matrix&>(dTauDq,
                                                                                     dTauDqd);
      });
  out.qdd = work.qdd;
  return ok;
}

/// Forward dynamics and its derivatives into data.qdd, data.dqddDq, data.dqddDqd and
/// data.dqddDu (inverse dynamics' into data.dtauDq, data.dtauDqd; B, h and the factorisation of
/// B as forwardDynamics(arm, data, ...) leaves them); false (everything NaN) if B(q) is not
/// positive definite. Allocates nothing (both models, fixed and run-time sizes).
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedU>
bool forwardDynamicsDerivatives(const ArmT& arm, DerivativesData<ArmT, Plan>& data,
                                const Eigen::MatrixBase<DerivedQ>& q,
                                const Eigen::MatrixBase<DerivedV>& qd,
                                const Eigen::MatrixBase<DerivedU>& u) noexcept {
  return detail::forwardDerivativesFrom(
      arm, data, q, qd, u, data.dqddDq, data.dqddDqd, data.dqddDu, data.inverse, data.rhs,
      [&](const typename ArmT::Vector& qdd) {
        if (arm.usesRecursion()) {
          detail::nonlinearInverseDerivatives(arm, data.nonlinearScratch(), q, qd, qdd, data.dtauDq,
                                              data.dtauDqd);
        } else {
          detail::firstOrderInverseDerivatives(arm, data, q, qd, qdd);
        }
        return std::pair<const typename ArmT::Matrix&, const typename ArmT::Matrix&>(data.dtauDq,
                                                                                     data.dtauDqd);
      });
}

}  // namespace flexlink
