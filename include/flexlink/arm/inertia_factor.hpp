/// \file
/// B(q) factorised once per call and solved for any number of right-hand sides: forward
/// dynamics (one), its derivatives (2N + n), the integrators' Jacobians.
///
/// The first-order model makes the block A of B over the last link's coordinates
/// S = (theta_n, delta_n*) constant (Arm::lastLinkBlockInverse, formed at setup). For fixed
/// sizes it is eliminated, so only the Schur complement over the other coordinates R is
/// factorised at run time:
///   Y = B_RS A^-1,  x_R = (B_RR - Y B_SR)^-1 (b_R - Y b_S),  x_S = A^-1 b_S - Y^T x_R
/// (three divisions instead of six for the paper's arm, and one for a Schur complement of size
/// <= 3, by cofactors). Other arms factorise all of B (core/cholesky.hpp, SpdFactor).
#pragma once

#include <Eigen/Core>
#include <limits>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/core/cholesky.hpp"

namespace flexlink {

template <class ArmT>
class InertiaFactor {
 public:
  using Traits = typename ArmT::Traits;
  static constexpr int NC = Traits::coordinates, S = Traits::lastLinkBlock, n = Traits::links;
  /// Whether the type allows the elimination (the arm decides at setup: eliminatesLastLink).
  static constexpr bool eliminable = NC != Eigen::Dynamic && S != Eigen::Dynamic && S <= NC;

  InertiaFactor() = default;
  /// Sized for `arm`: factor() then allocates nothing, also for run-time sizes.
  explicit InertiaFactor(const ArmT& arm) : full_(arm.coordinates()) {}

  /// Factorises B(q); false if it is not positive definite (solves then give NaN).
  EIGEN_ALWAYS_INLINE bool factor(const ArmT& arm, const typename ArmT::Matrix& B) noexcept {
    if constexpr (eliminable) {
      eliminated_ = arm.eliminatesLastLink();
      if (eliminated_) {
        if constexpr (R > 0) {
          Eigen::Matrix<double, R, S> coupling;  // B_RS
          Eigen::Matrix<double, R, R> schur;     // B_RR - B_RS A^-1 B_SR
          for (int i = 0; i < R; ++i) {
            for (int j = 0; j < S; ++j) coupling(i, j) = B(rIndex(i), sIndex(j));
            for (int j = 0; j < R; ++j) schur(i, j) = B(rIndex(i), rIndex(j));
          }
          // (coefficient-based products: Eigen's blocked GEMM, which it picks above 20 for
          // rows + cols + depth, packs and blocks these small fixed sizes at a loss)
          Y_.noalias() = coupling.lazyProduct(arm.lastLinkBlockInverse());
          schur.noalias() -= Y_.lazyProduct(coupling.transpose());  // (lower triangle read)
          ok_ = schur_.factor(schur);
        } else {
          ok_ = true;  // one link: B = A
        }
        return ok_;
      }
    }
    ok_ = full_.factor(B);
    return ok_;
  }
  bool ok() const noexcept { return ok_; }

  /// b <- B^-1 b for a vector or the N x k columns of a matrix (all NaN if B was not PD).
  template <class DerivedB>
  EIGEN_ALWAYS_INLINE void solveInPlace(const ArmT& arm,
                                        Eigen::MatrixBase<DerivedB>& b) const noexcept {
    if (!ok_) {
      b.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    if constexpr (eliminable) {
      if (eliminated_) {
        constexpr int K = DerivedB::ColsAtCompileTime;
        const Eigen::Index k = b.cols();
        Eigen::Matrix<double, S, K> bS(S, k);
        for (int j = 0; j < S; ++j) bS.row(j) = b.row(sIndex(j));
        Eigen::Matrix<double, S, K> xS(S, k);
        xS.noalias() = arm.lastLinkBlockInverse() * bS;
        if constexpr (R > 0) {
          Eigen::Matrix<double, R, K> bR(R, k);
          for (int i = 0; i < R; ++i) bR.row(i) = b.row(rIndex(i));
          bR.noalias() -= Y_ * bS;
          schur_.solveInPlace(bR);
          xS.noalias() -= Y_.transpose() * bR;
          for (int i = 0; i < R; ++i) b.row(rIndex(i)) = bR.row(i);
        }
        for (int j = 0; j < S; ++j) b.row(sIndex(j)) = xS.row(j);
        return;
      }
    }
    full_.solveInPlace(b);
  }

  /// B^-1 (all NaN if B was not PD). With the elimination, in blocks over (R, S):
  ///   [[T, -T Y], [-Y^T T, A^-1 + Y^T T Y]],  T the inverse of the Schur complement.
  EIGEN_ALWAYS_INLINE void inverse(const ArmT& arm, typename ArmT::Matrix& out) const noexcept {
    const int N = arm.coordinates();
    if constexpr (eliminable && R > 0 && decltype(schur_)::byInverse) {
      if (ok_ && eliminated_) {
        const Eigen::Matrix<double, R, R>& T = schur_.inverseMatrix();
        const Eigen::Matrix<double, R, S> TY = T * Y_;
        Eigen::Matrix<double, S, S> SS = arm.lastLinkBlockInverse();
        SS.noalias() += Y_.transpose() * TY;
        for (int i = 0; i < R; ++i) {
          for (int j = 0; j < R; ++j) out(rIndex(i), rIndex(j)) = T(i, j);
          for (int j = 0; j < S; ++j)
            out(rIndex(i), sIndex(j)) = out(sIndex(j), rIndex(i)) = -TY(i, j);
        }
        for (int i = 0; i < S; ++i) {
          for (int j = 0; j < S; ++j) out(sIndex(i), sIndex(j)) = SS(i, j);
        }
        return;
      }
    }
    out.setIdentity(N, N);
    solveTransposedInPlace(arm, out);  // (B^-1 is symmetric)
  }

  /// Solves B X = R for the right-hand sides given as the columns of Rt = R^T (k x N), which is
  /// overwritten with X^T: every step then works on contiguous columns of Rt (vectorised across
  /// the right-hand sides).
  template <class DerivedRt>
  EIGEN_ALWAYS_INLINE void solveTransposedInPlace(const ArmT& arm,
                                                  Eigen::MatrixBase<DerivedRt>& Rt) const noexcept {
    if (!ok_) {
      Rt.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    if constexpr (eliminable) {
      if (eliminated_) {
        constexpr int K = DerivedRt::RowsAtCompileTime;
        const Eigen::Index k = Rt.rows();
        Eigen::Matrix<double, K, S> bS(k, S);
        for (int j = 0; j < S; ++j) bS.col(j) = Rt.col(sIndex(j));
        Eigen::Matrix<double, K, S> xS(k, S);
        xS.noalias() = bS * arm.lastLinkBlockInverse();  // (A^-1 symmetric)
        if constexpr (R > 0) {
          Eigen::Matrix<double, K, R> bR(k, R);
          for (int i = 0; i < R; ++i) bR.col(i) = Rt.col(rIndex(i));
          bR.noalias() -= bS * Y_.transpose();
          schur_.solveTransposedInPlace(bR);
          xS.noalias() -= bR * Y_;
          for (int i = 0; i < R; ++i) Rt.col(rIndex(i)) = bR.col(i);
        }
        for (int j = 0; j < S; ++j) Rt.col(sIndex(j)) = xS.col(j);
        return;
      }
    }
    full_.solveTransposedInPlace(Rt);
  }

 private:
  static constexpr int R = eliminable ? NC - S : 0;
  static constexpr int RS = R > 0 ? R : 1, SS = eliminable ? S : 1;  // storage sizes
  static constexpr int sIndex(int k) { return k == 0 ? n - 1 : NC - S + k; }
  static constexpr int rIndex(int k) { return k < n - 1 ? k : k + 1; }

  Eigen::Matrix<double, RS, SS> Y_;  // B_RS A^-1
  SpdFactor<RS> schur_;              // of the Schur complement
  SpdFactor<NC> full_;               // of B, when not eliminating
  bool eliminated_ = false, ok_ = false;
};

}  // namespace flexlink
