/// \file
/// Solves A x = b for a symmetric positive definite A by Cholesky factorisation, the inner
/// step of forward dynamics (qdd = B^-1 (...)). Sizes 1-3 use cofactors (one division),
/// other small fixed sizes a fully unrolled in-place L D L^T factorisation (no pivoting), the
/// rest Eigen::LLT. choleskySolveTransposedInPlace takes many right-hand sides as the rows of a
/// matrix (derivatives.hpp).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>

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
/// lower triangle read): one division per column and no square roots on the serial path.
/// False if A is not numerically positive definite.
template <class DerivedA, int N = DerivedA::RowsAtCompileTime>
bool ldltInPlace(Eigen::MatrixBase<DerivedA>& A, double (&inverseDiagonal)[N]) noexcept {
  double diagonal[N], scaled[N];
  for (int j = 0; j < N; ++j) {
    double d = A(j, j);
    for (int k = 0; k < j; ++k) {
      scaled[k] = A(j, k) * diagonal[k];  // L_jk d_k
      d -= A(j, k) * scaled[k];
    }
    if (!(d > 0.0)) return false;
    diagonal[j] = d;
    inverseDiagonal[j] = 1.0 / d;
    for (int i = j + 1; i < N; ++i) {
      double s = A(i, j);
      for (int k = 0; k < j; ++k) s -= A(i, k) * scaled[k];
      A(i, j) = s * inverseDiagonal[j];
    }
  }
  return true;
}
}  // namespace detail

/// Overwrites b (a vector, or a matrix of right-hand sides) with A^-1 b; A is used as scratch
/// (only its lower triangle is read).
/// Returns false, and fills b with NaN, if A is not numerically positive definite.
template <class DerivedA, class DerivedB>
bool choleskySolveInPlace(Eigen::MatrixBase<DerivedA>& A, Eigen::MatrixBase<DerivedB>& b) noexcept {
  constexpr int N = DerivedA::RowsAtCompileTime;
  const auto fail = [&b] {
    b.setConstant(std::numeric_limits<double>::quiet_NaN());
    return false;
  };
  if constexpr (N == 1) {
    if (!(A(0, 0) > 0.0)) return fail();
    b.row(0) /= A(0, 0);
    return true;
  } else if constexpr (N == 2 || N == 3) {
    Eigen::Matrix<double, N, N> inverse;
    if (!spdInverseByCofactors(A, inverse)) return fail();
    b = (inverse * b).eval();
    return true;
  } else if constexpr (N != Eigen::Dynamic && N <= 12) {
    double inverseDiagonal[N];
    if (!detail::ldltInPlace(A, inverseDiagonal)) return fail();
    for (int c = 0; c < b.cols(); ++c) {  // (one column for a vector b)
      auto x = b.col(c);
      for (int i = 0; i < N; ++i) {  // L y = b
        for (int k = 0; k < i; ++k) x(i) -= A(i, k) * x(k);
      }
      for (int i = 0; i < N; ++i) x(i) *= inverseDiagonal[i];
      for (int i = N - 1; i >= 0; --i) {  // L^T x = D^-1 y
        for (int k = i + 1; k < N; ++k) x(i) -= A(k, i) * x(k);
      }
    }
    return true;
  } else {
    const Eigen::LLT<typename DerivedA::PlainObject> llt(A);
    if (llt.info() != Eigen::Success) return fail();
    llt.solveInPlace(b);
    return true;
  }
}

/// Solves A X = R for many right-hand sides given as the columns of Rt = R^T (k x N), which is
/// overwritten with X^T: the substitutions then run over contiguous columns of Rt (vectorised
/// across the right-hand sides). False, and NaN, if A is not numerically positive definite.
template <class DerivedA, class DerivedRt>
bool choleskySolveTransposedInPlace(Eigen::MatrixBase<DerivedA>& A,
                                    Eigen::MatrixBase<DerivedRt>& Rt) noexcept {
  constexpr int N = DerivedA::RowsAtCompileTime;
  if constexpr (N != Eigen::Dynamic && N > 3 && N <= 12) {
    double inverseDiagonal[N];
    if (!detail::ldltInPlace(A, inverseDiagonal)) {
      Rt.setConstant(std::numeric_limits<double>::quiet_NaN());
      return false;
    }
    for (int i = 0; i < N; ++i) {  // L Y = R
      for (int k = 0; k < i; ++k) Rt.col(i) -= A(i, k) * Rt.col(k);
    }
    for (int i = 0; i < N; ++i) Rt.col(i) *= inverseDiagonal[i];
    for (int i = N - 1; i >= 0; --i) {  // L^T X = D^-1 Y
      for (int k = i + 1; k < N; ++k) Rt.col(i) -= A(k, i) * Rt.col(k);
    }
    return true;
  } else {
    Eigen::Matrix<double, DerivedRt::ColsAtCompileTime, DerivedRt::RowsAtCompileTime> R =
        Rt.transpose();
    const bool ok = choleskySolveInPlace(A, R);
    Rt = R.transpose();
    return ok;
  }
}

}  // namespace flexlink
