/// \file
/// Solves A x = b for a symmetric positive definite A by Cholesky factorisation, the inner
/// step of forward dynamics (qdd = B^-1 (...)). Sizes 1-3 use cofactors (one division),
/// other small fixed sizes a fully unrolled in-place L D L^T factorisation (no pivoting), the
/// rest Eigen::LLT.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>

namespace flexlink {

/// Overwrites b with A^-1 b; A is used as scratch (only its lower triangle is read).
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
    b(0) /= A(0, 0);
    return true;
  } else if constexpr (N == 2 || N == 3) {
    // Cofactors: one division, off the serial chain of a factorisation; positive definiteness
    // by Sylvester's criterion (leading minors > 0). Lower triangle only.
    const double a00 = A(0, 0), a10 = A(1, 0), a11 = A(1, 1);
    const double minor2 = a00 * a11 - a10 * a10;
    if (!(a00 > 0.0) || !(minor2 > 0.0)) return fail();
    if constexpr (N == 2) {
      const double inv = 1.0 / minor2, b0 = b(0), b1 = b(1);
      b(0) = (a11 * b0 - a10 * b1) * inv;
      b(1) = (a00 * b1 - a10 * b0) * inv;
    } else {
      const double a20 = A(2, 0), a21 = A(2, 1), a22 = A(2, 2);
      const double c00 = a11 * a22 - a21 * a21, c01 = a21 * a20 - a10 * a22,
                   c02 = a10 * a21 - a11 * a20, c11 = a00 * a22 - a20 * a20,
                   c12 = a10 * a20 - a00 * a21;
      const double det = a00 * c00 + a10 * c01 + a20 * c02;
      if (!(det > 0.0)) return fail();
      const double inv = 1.0 / det, b0 = b(0), b1 = b(1), b2 = b(2);
      b(0) = (c00 * b0 + c01 * b1 + c02 * b2) * inv;
      b(1) = (c01 * b0 + c11 * b1 + c12 * b2) * inv;
      b(2) = (c02 * b0 + c12 * b1 + minor2 * b2) * inv;
    }
    return true;
  } else if constexpr (N != Eigen::Dynamic && N <= 12) {
    // A = L D L^T (unit L in the strict lower triangle): one division per column and no
    // square roots on the serial path.
    double diagonal[N], inverseDiagonal[N], scaled[N];
    for (int j = 0; j < N; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) {
        scaled[k] = A(j, k) * diagonal[k];  // L_jk d_k
        d -= A(j, k) * scaled[k];
      }
      if (!(d > 0.0)) return fail();
      diagonal[j] = d;
      inverseDiagonal[j] = 1.0 / d;
      for (int i = j + 1; i < N; ++i) {
        double s = A(i, j);
        for (int k = 0; k < j; ++k) s -= A(i, k) * scaled[k];
        A(i, j) = s * inverseDiagonal[j];
      }
    }
    for (int i = 0; i < N; ++i) {  // L y = b
      for (int k = 0; k < i; ++k) b(i) -= A(i, k) * b(k);
    }
    for (int i = 0; i < N; ++i) b(i) *= inverseDiagonal[i];
    for (int i = N - 1; i >= 0; --i) {  // L^T x = D^-1 y
      for (int k = i + 1; k < N; ++k) b(i) -= A(k, i) * b(k);
    }
    return true;
  } else {
    const Eigen::LLT<typename DerivedA::PlainObject> llt(A);
    if (llt.info() != Eigen::Success) return fail();
    llt.solveInPlace(b);
    return true;
  }
}

}  // namespace flexlink
