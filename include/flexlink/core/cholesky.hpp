/// \file
/// Solves A x = b for a symmetric positive definite A by Cholesky factorisation, the inner
/// step of forward dynamics (qdd = B^-1 (...)). Small fixed sizes use a fully unrolled
/// in-place L D L^T factorisation (no pivoting); others use Eigen::LLT.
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
  if constexpr (N != Eigen::Dynamic && N <= 12) {
    // A = L D L^T (unit L in the strict lower triangle): one division per column and no
    // square roots on the serial path.
    double diagonal[N], inverseDiagonal[N], scaled[N];
    for (int j = 0; j < N; ++j) {
      double d = A(j, j);
      for (int k = 0; k < j; ++k) {
        scaled[k] = A(j, k) * diagonal[k];  // L_jk d_k
        d -= A(j, k) * scaled[k];
      }
      if (!(d > 0.0)) {
        b.setConstant(std::numeric_limits<double>::quiet_NaN());
        return false;
      }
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
    if (llt.info() != Eigen::Success) {
      b.setConstant(std::numeric_limits<double>::quiet_NaN());
      return false;
    }
    llt.solveInPlace(b);
    return true;
  }
}

}  // namespace flexlink
