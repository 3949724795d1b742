/// \file
/// Symmetric positive definite solves, the inner step of forward dynamics (qdd = B^-1 (...)):
/// SpdFactor factorises once and solves many right-hand sides. Sizes 1-3 use cofactors (one
/// division), other small sizes (fixed up to 32, run-time up to 12) an in-place L D L^T
/// factorisation (no pivoting), the rest Eigen::LLT.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

namespace flexlink {

/// Inverse of a symmetric positive definite 2x2 or 3x3 matrix by cofactors: one division, off
/// the serial chain of a factorisation; positive definiteness by Sylvester's criterion (leading
/// minors > 0). Reads the lower triangle only. False (inverse unset) if A is not PD.
template <class DerivedA, class DerivedInverse>
EIGEN_ALWAYS_INLINE bool spdInverseByCofactors(
    const Eigen::MatrixBase<DerivedA>& A, Eigen::MatrixBase<DerivedInverse>& inverse) noexcept {
  constexpr int N = DerivedA::RowsAtCompileTime;
  static_assert(N == 2 || N == 3, "spdInverseByCofactors: 2x2 or 3x3");
  const double a00 = A(0, 0), a10 = A(1, 0), a11 = A(1, 1);
  const double minor2 = a00 * a11 - a10 * a10;
  if (!(a00 > 0.0) || !(minor2 > 0.0)) return false;
  if constexpr (N == 2) {
    const double inv = 1.0 / minor2;
    inverse(0, 0) = a11 * inv;
    inverse(1, 1) = a00 * inv;
    inverse(0, 1) = inverse(1, 0) = -a10 * inv;
  } else {
    const double a20 = A(2, 0), a21 = A(2, 1), a22 = A(2, 2);
    const double c00 = a11 * a22 - a21 * a21, c01 = a21 * a20 - a10 * a22,
                 c02 = a10 * a21 - a11 * a20, c11 = a00 * a22 - a20 * a20,
                 c12 = a10 * a20 - a00 * a21;
    const double det = a00 * c00 + a10 * c01 + a20 * c02;
    if (!(det > 0.0)) return false;
    const double inv = 1.0 / det;
    inverse(0, 0) = c00 * inv;
    inverse(1, 1) = c11 * inv;
    inverse(2, 2) = minor2 * inv;
    inverse(0, 1) = inverse(1, 0) = c01 * inv;
    inverse(0, 2) = inverse(2, 0) = c02 * inv;
    inverse(1, 2) = inverse(2, 1) = c12 * inv;
  }
  return true;
}

namespace detail {
/// A = L D L^T in place for a small fixed-size A (unit L in the strict lower triangle, only the
/// lower triangle read; the upper triangle and the diagonal are left as scratch): one division
/// per column and no square roots on the serial path. Column j is updated by whole columns,
/// A_j -= (L_jk d_k) A_k for k < j (fixed-length, vectorised), which forms d_j on the diagonal
/// and d_j L_ij below it. False if A is not numerically positive definite.
/// ZeroAbove: also zero each column on and above the diagonal (for ldltSolvePadded).
template <int N, bool ZeroAbove, class DerivedA>
bool ldltInPlace(Eigen::MatrixBase<DerivedA>& A, double* inverseDiagonal) noexcept {
  double diagonal[N];
  for (int j = 0; j < N; ++j) {
    for (int k = 0; k < j; ++k) A.col(j) -= (A(j, k) * diagonal[k]) * A.col(k);
    const double d = A(j, j);
    if (!(d > 0.0)) return false;
    diagonal[j] = d;
    inverseDiagonal[j] = 1.0 / d;
    A.col(j) *= inverseDiagonal[j];
    if constexpr (ZeroAbove) A.col(j).head(j + 1).setZero();
  }
  return true;
}

/// x <- A^-1 x for one column x, from ldltInPlace's L (strict lower triangle of m) and D^-1.
template <int N, class DerivedM, class DerivedX>
EIGEN_ALWAYS_INLINE void ldltSolveColumn(const Eigen::MatrixBase<DerivedM>& m,
                                         const double* inverseDiagonal, DerivedX&& x) noexcept {
  for (int i = 0; i < N; ++i) {  // L y = b
    for (int k = 0; k < i; ++k) x(i) -= m(i, k) * x(k);
  }
  for (int i = 0; i < N; ++i) x(i) *= inverseDiagonal[i];
  for (int i = N - 1; i >= 0; --i) {  // L^T x = D^-1 y
    for (int k = i + 1; k < N; ++k) x(i) -= m(k, i) * x(k);
  }
}

/// x <- A^-1 x for one column x from ldltInPlace's L, stored with zeros on and above the
/// diagonal in columns padded with zero rows to Rows (whole SIMD packets): both substitutions
/// by whole columns, L y = b as y -= L_k y_k and L^T x = D^-1 y as x_i -= L_i . x.
template <int N, int Rows, class DerivedM, class DerivedX>
EIGEN_ALWAYS_INLINE void ldltSolvePadded(const Eigen::MatrixBase<DerivedM>& m,
                                         const double* inverseDiagonal, DerivedX&& x) noexcept {
  Eigen::Matrix<double, Rows, 1> y;
  y.template head<N>() = x;
  if constexpr (Rows > N) y.template tail<Rows - N>().setZero();
  for (int k = 0; k + 1 < N; ++k) y -= m.col(k) * y(k);
  y.template head<N>().array() *= Eigen::Map<const Eigen::Array<double, N, 1>>(inverseDiagonal);
  for (int i = N - 2; i >= 0; --i) y(i) -= m.col(i).dot(y);
  x = y.template head<N>();
}

/// Rt <- Rt A^-T for the right-hand sides as the columns of Rt (k x N): the same substitutions
/// on whole columns of Rt (vectorised across the right-hand sides).
template <int N, class DerivedM, class DerivedRt>
EIGEN_ALWAYS_INLINE void ldltSolveTransposed(const Eigen::MatrixBase<DerivedM>& m,
                                             const double* inverseDiagonal,
                                             Eigen::MatrixBase<DerivedRt>& Rt) noexcept {
  for (int i = 0; i < N; ++i) {  // L Y = R
    for (int k = 0; k < i; ++k) Rt.col(i) -= m(i, k) * Rt.col(k);
  }
  for (int i = 0; i < N; ++i) Rt.col(i) *= inverseDiagonal[i];
  for (int i = N - 1; i >= 0; --i) {  // L^T X = D^-1 Y
    for (int k = i + 1; k < N; ++k) Rt.col(i) -= m(k, i) * Rt.col(k);
  }
}

/// Calls f(std::integral_constant<int, S>) for the run-time size n = S in 1..Max; false if n is
/// outside that range.
template <int Max, class F, int... S>
EIGEN_ALWAYS_INLINE bool withSmallSize(Eigen::Index n, F&& f,
                                       std::integer_sequence<int, S...>) noexcept {
  return ((n == S + 1 ? (f(std::integral_constant<int, S + 1>{}), true) : false) || ...);
}
template <int Max, class F>
EIGEN_ALWAYS_INLINE bool withSmallSize(Eigen::Index n, F&& f) noexcept {
  return withSmallSize<Max>(n, f, std::make_integer_sequence<int, Max>{});
}
}  // namespace detail

/// A symmetric positive definite N x N matrix factorised once (Pinocchio's cholesky::decompose)
/// and solved for any number of right-hand sides (cholesky::solve): N = 1-3 by its inverse from
/// cofactors (one division), other fixed N <= 32 by an in-place L D L^T of whole columns (fewer
/// instructions than Eigen::LLT there: forward dynamics 4x5, Schur size 18, 43.7k -> 40.2k per
/// call), run-time sizes up to 12 by the same L D L^T of their size (chosen per call: one
/// instantiation per size), the rest by Eigen::LLT
/// (sized at construction, then allocation-free). Reads the lower triangle of A only.
template <int N>
class SpdFactor {
 public:
  using Matrix = Eigen::Matrix<double, N, N>;
  static constexpr bool byInverse = N != Eigen::Dynamic && N <= 3;
  static constexpr bool byLdlt = N != Eigen::Dynamic && N > 3 && N <= 32;
  /// Largest run-time size factorised by the unrolled L D L^T (above it: Eigen::LLT).
  static constexpr int smallRunTimeSize = 12;

  SpdFactor() = default;
  /// Sized for size x size matrices: factor() of such a matrix then allocates nothing.
  explicit SpdFactor(Eigen::Index size) : llt_(makeLlt(size)) {
    if constexpr (N == Eigen::Dynamic) {
      if (size <= smallRunTimeSize) m_.resize(size, size);
    }
  }

  /// Factorises A; false if it is not numerically positive definite (solves then give NaN).
  template <class DerivedA>
  EIGEN_DONT_INLINE bool factor(const Eigen::MatrixBase<DerivedA>& A) noexcept {
    if constexpr (N == 1) {
      ok_ = A(0, 0) > 0.0;
      m_(0, 0) = 1.0 / A(0, 0);
    } else if constexpr (byInverse) {
      ok_ = spdInverseByCofactors(A, m_);
    } else if constexpr (byLdlt) {
      m_.template topRows<N>() = A;
      // (at every call: a refused A with NaN leaves NaN in the padding, which the whole-column
      // solve would read)
      if constexpr (Rows > N) m_.template bottomRows<Rows - N>().setZero();
      ok_ = detail::ldltInPlace<N, wholeColumns>(m_, inverseDiagonal_);
    } else {
      if constexpr (N == Eigen::Dynamic) {
        small_ = A.rows() == m_.rows() &&
                 detail::withSmallSize<smallRunTimeSize>(A.rows(), [&](auto size) {
                   constexpr int S = decltype(size)::value;
                   Eigen::Map<Eigen::Matrix<double, S, S>> m(m_.data());
                   m = A;
                   ok_ = detail::ldltInPlace<S, false>(m, inverseDiagonal_);
                 });
        if (small_) return ok_;
      }
      llt_.compute(A);
      // (Eigen::LLT tests pivots by x <= 0, which NaN passes: a NaN in A's lower triangle
      // reaches the diagonal of L)
      ok_ = llt_.info() == Eigen::Success && llt_.matrixLLT().diagonal().allFinite();
    }
    return ok_;
  }
  bool ok() const noexcept { return ok_; }
  /// A^-1 itself, for N <= 3 (byInverse) after a successful factor().
  const Matrix& inverseMatrix() const noexcept {
    static_assert(byInverse, "SpdFactor::inverseMatrix: sizes 1-3");
    return m_;
  }

  /// b <- A^-1 b for a vector or the columns of a matrix (all NaN if A was not PD).
  template <class DerivedB>
  void solveInPlace(Eigen::MatrixBase<DerivedB>& b) const noexcept {
    if (!ok_) {
      b.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    if constexpr (byInverse) {
      b = (m_ * b).eval();
    } else if constexpr (byLdlt) {
      if constexpr (DerivedB::ColsAtCompileTime != 1) {  // many columns: vectorise across them
        if (b.cols() > 1) {
          Eigen::Matrix<double, DerivedB::ColsAtCompileTime, N> t = b.transpose();
          solveTransposedInPlace(t);
          b = t.transpose();
          return;
        }
      }
      for (Eigen::Index c = 0; c < b.cols(); ++c) {  // (one column for a vector b)
        if constexpr (wholeColumns) {
          detail::ldltSolvePadded<N, Rows>(m_, inverseDiagonal_, b.col(c));
        } else {
          detail::ldltSolveColumn<N>(m_, inverseDiagonal_, b.col(c));
        }
      }
    } else {
      if constexpr (N == Eigen::Dynamic) {
        if (small_) {
          detail::withSmallSize<smallRunTimeSize>(m_.rows(), [&](auto size) {
            constexpr int S = decltype(size)::value;
            const Eigen::Map<const Eigen::Matrix<double, S, S>> m(m_.data());
            for (Eigen::Index c = 0; c < b.cols(); ++c) {
              detail::ldltSolveColumn<S>(m, inverseDiagonal_, b.col(c));
            }
          });
          return;
        }
      }
      llt_.solveInPlace(b);
    }
  }

  /// Solves A X = R for the right-hand sides given as the columns of Rt = R^T (k x N), which is
  /// overwritten with X^T: the substitutions run over contiguous columns of Rt (vectorised
  /// across the right-hand sides).
  template <class DerivedRt>
  void solveTransposedInPlace(Eigen::MatrixBase<DerivedRt>& Rt) const noexcept {
    if (!ok_) {
      Rt.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    if constexpr (byLdlt) {
      detail::ldltSolveTransposed<N>(m_, inverseDiagonal_, Rt);
    } else if constexpr (byInverse) {
      Rt = (Rt * m_).eval();  // (A^-1 symmetric)
    } else {
      if constexpr (N == Eigen::Dynamic) {
        if (small_) {
          detail::withSmallSize<smallRunTimeSize>(m_.rows(), [&](auto size) {
            constexpr int S = decltype(size)::value;
            const Eigen::Map<const Eigen::Matrix<double, S, S>> m(m_.data());
            detail::ldltSolveTransposed<S>(m, inverseDiagonal_, Rt);
          });
          return;
        }
      }
      // Rt <- Rt A^-1 = Rt L^-T L^-1, from the right (no transposed copy: nothing allocated)
      llt_.matrixU().template solveInPlace<Eigen::OnTheRight>(Rt);
      llt_.matrixL().template solveInPlace<Eigen::OnTheRight>(Rt);
    }
  }

 private:
  struct None {};
  using Llt = std::conditional_t<byInverse || byLdlt, None, Eigen::LLT<Matrix>>;
  static constexpr int Diagonal = byLdlt ? N : (N == Eigen::Dynamic ? smallRunTimeSize : 1);
  // L D L^T's columns padded with zero rows to whole SIMD packets (its column updates then have
  // no scalar tail: with AVX, Schur size 25 took 16.5k instructions against 10.8k at 24)
  static constexpr int Packet = Eigen::internal::packet_traits<double>::size;
  static constexpr int Rows = byLdlt ? (N + Packet - 1) / Packet * Packet : N;
  // one right-hand side by whole columns (ldltSolvePadded) from 24 rows, else by scalar
  // substitutions (callgrind, forward dynamics: 6x5 -3.8% and 6x4 -2% by columns, 3x5 and 5x3
  // +1% by columns, counting the zeros the factorisation then writes)
  static constexpr bool wholeColumns = byLdlt && Rows >= 24;
  // A^-1, or L (strict lower) and D; for run-time sizes up to smallRunTimeSize, L of that size
  std::conditional_t<byLdlt, Eigen::Matrix<double, Rows, N>,
                     std::conditional_t<byInverse || N == Eigen::Dynamic, Matrix, None>>
      m_;
  double inverseDiagonal_[Diagonal] = {};
  static Llt makeLlt(Eigen::Index size) {
    if constexpr (std::is_same_v<Llt, None>) {
      static_cast<void>(size);
      return None{};
    } else {
      return Llt(size);
    }
  }
  Llt llt_;
  bool ok_ = false;
  bool small_ = false;  // run-time size factorised by the unrolled L D L^T
};

/// Overwrites b (a vector, or a matrix of right-hand sides) with A^-1 b (SpdFactor).
/// Returns false, and fills b with NaN, if A is not numerically positive definite.
template <class DerivedA, class DerivedB>
bool choleskySolveInPlace(const Eigen::MatrixBase<DerivedA>& A,
                          Eigen::MatrixBase<DerivedB>& b) noexcept {
  SpdFactor<DerivedA::RowsAtCompileTime> factor(A.rows());
  factor.factor(A);
  factor.solveInPlace(b);
  return factor.ok();
}

/// Solves A X = R for many right-hand sides given as the columns of Rt = R^T (k x N), which is
/// overwritten with X^T. False, and NaN, if A is not numerically positive definite.
template <class DerivedA, class DerivedRt>
bool choleskySolveTransposedInPlace(const Eigen::MatrixBase<DerivedA>& A,
                                    Eigen::MatrixBase<DerivedRt>& Rt) noexcept {
  SpdFactor<DerivedA::RowsAtCompileTime> factor(A.rows());
  factor.factor(A);
  factor.solveTransposedInPlace(Rt);
  return factor.ok();
}

}  // namespace flexlink
