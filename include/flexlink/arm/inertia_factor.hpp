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
/// <= 3, by cofactors). Arms sized at run time whose sizes are in GeneratedKernelSizes (a
/// DynamicArm read from a file) run the same fixed-size elimination, chosen by their sizes.
/// Other arms factorise all of B (core/cholesky.hpp, SpdFactor).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <limits>
#include <type_traits>
#include <utility>
#include <variant>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/core/cholesky.hpp"

namespace flexlink {

namespace detail {

/// The elimination of the last link's constant block A (file comment) for NC coordinates, a
/// block of S and n links, with A^-1 passed to each call (`Ainv`, S x S).
template <int NC, int S, int n>
class LastLinkElimination {
 public:
  static constexpr int coordinates = NC, block = S;
  static constexpr int R = NC - S;  ///< size of the Schur complement

  template <class DerivedA, class DerivedB>
  EIGEN_ALWAYS_INLINE bool factor(const Eigen::MatrixBase<DerivedA>& Ainv,
                                  const Eigen::MatrixBase<DerivedB>& B) noexcept {
    if constexpr (R > 0) {
      Eigen::Matrix<double, R, S> coupling;  // B_RS
      Eigen::Matrix<double, R, R> schur;     // B_RR - B_RS A^-1 B_SR
      for (int i = 0; i < R; ++i) {
        for (int j = 0; j < S; ++j) coupling(i, j) = B(rIndex(i), sIndex(j));
        for (int j = 0; j < R; ++j) schur(i, j) = B(rIndex(i), rIndex(j));
      }
      // (coefficient-based products: Eigen's blocked GEMM, which it picks above 20 for
      // rows + cols + depth, packs and blocks these small fixed sizes at a loss)
      Y_.noalias() = coupling.lazyProduct(Ainv);
      schur.noalias() -= Y_.lazyProduct(coupling.transpose());  // (lower triangle read)
      return schur_.factor(schur);
    } else {
      static_cast<void>(Ainv);
      static_cast<void>(B);
      return true;  // one link: B = A
    }
  }

  /// b <- B^-1 b for a vector or the columns of a matrix.
  template <class DerivedA, class DerivedB>
  EIGEN_ALWAYS_INLINE void solveInPlace(const Eigen::MatrixBase<DerivedA>& Ainv,
                                        Eigen::MatrixBase<DerivedB>& b) const noexcept {
    constexpr int K = DerivedB::ColsAtCompileTime;
    const Eigen::Index k = b.cols();
    Eigen::Matrix<double, S, K> bS(S, k);
    for (int j = 0; j < S; ++j) bS.row(j) = b.row(sIndex(j));
    Eigen::Matrix<double, S, K> xS(S, k);
    xS.noalias() = Ainv * bS;
    if constexpr (R > 0) {
      Eigen::Matrix<double, R, K> bR(R, k);
      for (int i = 0; i < R; ++i) bR.row(i) = b.row(rIndex(i));
      bR.noalias() -= Y_ * bS;
      schur_.solveInPlace(bR);
      xS.noalias() -= Y_.transpose() * bR;
      for (int i = 0; i < R; ++i) b.row(rIndex(i)) = bR.row(i);
    }
    for (int j = 0; j < S; ++j) b.row(sIndex(j)) = xS.row(j);
  }

  /// Rt <- Rt B^-1 for right-hand sides as the columns of Rt (k x NC).
  template <class DerivedA, class DerivedRt>
  EIGEN_ALWAYS_INLINE void solveTransposedInPlace(const Eigen::MatrixBase<DerivedA>& Ainv,
                                                  Eigen::MatrixBase<DerivedRt>& Rt) const noexcept {
    constexpr int K = DerivedRt::RowsAtCompileTime;
    const Eigen::Index k = Rt.rows();
    Eigen::Matrix<double, K, S> bS(k, S);
    for (int j = 0; j < S; ++j) bS.col(j) = Rt.col(sIndex(j));
    Eigen::Matrix<double, K, S> xS(k, S);
    xS.noalias() = bS * Ainv;  // (A^-1 symmetric)
    if constexpr (R > 0) {
      Eigen::Matrix<double, K, R> bR(k, R);
      for (int i = 0; i < R; ++i) bR.col(i) = Rt.col(rIndex(i));
      bR.noalias() -= bS * Y_.transpose();
      schur_.solveTransposedInPlace(bR);
      xS.noalias() -= bR * Y_;
      for (int i = 0; i < R; ++i) Rt.col(rIndex(i)) = bR.col(i);
    }
    for (int j = 0; j < S; ++j) Rt.col(sIndex(j)) = xS.col(j);
  }

  /// B^-1 into `out` (NC x NC). With a Schur complement inverted by cofactors, in blocks over
  /// (R, S): [[T, -T Y], [-Y^T T, A^-1 + Y^T T Y]], T the inverse of the Schur complement.
  template <class DerivedA, class DerivedOut>
  EIGEN_ALWAYS_INLINE void inverse(const Eigen::MatrixBase<DerivedA>& Ainv,
                                   Eigen::MatrixBase<DerivedOut>& out) const noexcept {
    if constexpr (R > 0 && decltype(schur_)::byInverse) {
      const Eigen::Matrix<double, R, R>& T = schur_.inverseMatrix();
      const Eigen::Matrix<double, R, S> TY = T * Y_;
      Eigen::Matrix<double, S, S> SS = Ainv;
      SS.noalias() += Y_.transpose() * TY;
      for (int i = 0; i < R; ++i) {
        for (int j = 0; j < R; ++j) out(rIndex(i), rIndex(j)) = T(i, j);
        for (int j = 0; j < S; ++j)
          out(rIndex(i), sIndex(j)) = out(sIndex(j), rIndex(i)) = -TY(i, j);
      }
      for (int i = 0; i < S; ++i) {
        for (int j = 0; j < S; ++j) out(sIndex(i), sIndex(j)) = SS(i, j);
      }
    } else {
      out.setIdentity(NC, NC);
      solveTransposedInPlace(Ainv, out);  // (B^-1 is symmetric)
    }
  }

 private:
  static constexpr int RS = R > 0 ? R : 1;  // storage size
  static constexpr int sIndex(int k) { return k == 0 ? n - 1 : NC - S + k; }
  static constexpr int rIndex(int k) { return k < n - 1 ? k : k + 1; }

  Eigen::Matrix<double, RS, S> Y_;  // B_RS A^-1
  SpdFactor<RS> schur_;             // of the Schur complement
};

/// LastLinkElimination of an arm size (ArmSizes).
template <class Sizes>
struct EliminationOfSizes;
template <int Links, int... Modes>
struct EliminationOfSizes<ArmSizes<Links, Modes...>> {
  using Traits = ArmTraits<Links, Modes...>;
  using type = LastLinkElimination<Traits::coordinates, Traits::lastLinkBlock, Links>;
};

/// The eliminations of every size of a list, for arms sized at run time: no elimination
/// (std::monostate), or the one of the list's k-th size as alternative k + 1.
template <class List>
struct RunTimeElimination;
template <class... Sizes>
struct RunTimeElimination<ArmSizeList<Sizes...>> {
  using type = std::variant<std::monostate, typename EliminationOfSizes<Sizes>::type...>;
};

/// Makes alternative `index` of `v` current (default-constructed) unless it is.
template <class Variant, std::size_t... I>
void selectAlternative(Variant& v, std::size_t index, std::index_sequence<I...>) noexcept {
  if (v.index() == index) return;
  static_cast<void>(((I == index ? (v.template emplace<I>(), true) : false) || ...));
}

/// f(std::get<I>(v)) for the current alternative I > 0 of `v` (an inline chain of comparisons,
/// where std::visit may call through a table).
template <class Variant, class F, std::size_t... I>
EIGEN_ALWAYS_INLINE void visitAlternative(Variant& v, F&& f, std::index_sequence<0, I...>) {
  const std::size_t index = v.index();
  static_cast<void>(((I == index ? (f(*std::get_if<I>(&v)), true) : false) || ...));
}

}  // namespace detail

template <class ArmT>
class InertiaFactor {
 public:
  using Traits = typename ArmT::Traits;
  static constexpr int NC = Traits::coordinates, S = Traits::lastLinkBlock, n = Traits::links;
  /// Whether the type allows the elimination (the arm decides at setup: eliminatesLastLink);
  /// arms sized at run time choose the elimination of their sizes, if they have one.
  static constexpr bool eliminable = NC != Eigen::Dynamic && S != Eigen::Dynamic && S <= NC;

  InertiaFactor() = default;
  /// Sized for `arm`: factor() then allocates nothing, also for run-time sizes.
  explicit InertiaFactor(const ArmT& arm) : full_(arm.coordinates()) {}

  /// Factorises B(q); false if it is not positive definite (solves then give NaN).
  EIGEN_ALWAYS_INLINE bool factor(const ArmT& arm, const typename ArmT::Matrix& B) noexcept {
    eliminated_ = arm.eliminatesLastLink();
    if constexpr (eliminable) {
      if (eliminated_) {
        ok_ = elimination_.factor(arm.lastLinkBlockInverse(), B);
        return ok_;
      }
    } else if constexpr (runTimeSizes) {
      // (an arm sized at run time eliminates only for the sizes of GeneratedKernelSizes)
      const std::size_t alternative =
          eliminated_ ? static_cast<std::size_t>(arm.runTimeKernelIndex() + 1) : 0;
      detail::selectAlternative(elimination_, alternative, alternatives());
      if (eliminated_) {
        visitElimination(arm, [&](auto& e, const auto& Ainv) {
          using E = std::remove_const_t<std::remove_reference_t<decltype(e)>>;
          eigen_assert(B.rows() == E::coordinates && B.cols() == E::coordinates);
          using Fixed = Eigen::Matrix<double, E::coordinates, E::coordinates>;
          ok_ = e.factor(Ainv, Eigen::Map<const Fixed>(B.data()));
        });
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
        elimination_.solveInPlace(arm.lastLinkBlockInverse(), b);
        return;
      }
    } else if constexpr (runTimeSizes) {
      if (eliminated_) {
        visitElimination(arm, [&](const auto& e, const auto& Ainv) {
          using E = std::remove_const_t<std::remove_reference_t<decltype(e)>>;
          // fixed-size copies, in chunks of columns (allocation-free)
          inChunks<DerivedB::ColsAtCompileTime>(b.cols(), [&](Eigen::Index start, auto chunk) {
            constexpr int K = decltype(chunk)::value;
            Eigen::Matrix<double, E::coordinates, K> x;
            // (by coefficients: Eigen's packet copy between a run-time and a fixed size makes
            // g++ 12 -O3 -march=native warn of bounds in its never-taken branches)
            for (int c = 0; c < K; ++c) {
              for (int r = 0; r < E::coordinates; ++r) x(r, c) = b(r, start + c);
            }
            e.solveInPlace(Ainv, x);
            for (int c = 0; c < K; ++c) {
              for (int r = 0; r < E::coordinates; ++r) b(r, start + c) = x(r, c);
            }
          });
        });
        return;
      }
    }
    full_.solveInPlace(b);
  }

  /// B^-1 (all NaN if B was not PD). With the elimination and a Schur complement of size <= 3,
  /// by blocks (LastLinkElimination::inverse).
  EIGEN_ALWAYS_INLINE void inverse(const ArmT& arm, typename ArmT::Matrix& out) const noexcept {
    const int N = arm.coordinates();
    if (ok_ && eliminated_) {
      if constexpr (eliminable) {
        elimination_.inverse(arm.lastLinkBlockInverse(), out);
        return;
      } else if constexpr (runTimeSizes) {
        out.resize(N, N);  // (as setIdentity below: allocates only if `out` is not N x N)
        visitElimination(arm, [&](const auto& e, const auto& Ainv) {
          using E = std::remove_const_t<std::remove_reference_t<decltype(e)>>;
          Eigen::Map<Eigen::Matrix<double, E::coordinates, E::coordinates>> fixed(out.data());
          e.inverse(Ainv, fixed);
        });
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
        elimination_.solveTransposedInPlace(arm.lastLinkBlockInverse(), Rt);
        return;
      }
    } else if constexpr (runTimeSizes) {
      if (eliminated_) {
        visitElimination(arm, [&](const auto& e, const auto& Ainv) {
          using E = std::remove_const_t<std::remove_reference_t<decltype(e)>>;
          inChunks<DerivedRt::RowsAtCompileTime>(Rt.rows(), [&](Eigen::Index start, auto chunk) {
            constexpr int K = decltype(chunk)::value;
            Eigen::Matrix<double, K, E::coordinates> xt;
            for (int c = 0; c < E::coordinates; ++c) {
              for (int r = 0; r < K; ++r) xt(r, c) = Rt(start + r, c);
            }
            e.solveTransposedInPlace(Ainv, xt);
            for (int c = 0; c < E::coordinates; ++c) {
              for (int r = 0; r < K; ++r) Rt(start + r, c) = xt(r, c);
            }
          });
        });
        return;
      }
    }
    full_.solveTransposedInPlace(Rt);
  }

 private:
  static constexpr bool runTimeSizes = !Traits::fixedSize;
  using RunTime = typename detail::RunTimeElimination<GeneratedKernelSizes>::type;
  static constexpr auto alternatives() {
    return std::make_index_sequence<std::variant_size_v<RunTime>>{};
  }
  /// f(elimination, A^-1 as a fixed-size map) for the run-time sizes' elimination.
  template <class F>
  EIGEN_ALWAYS_INLINE void visitElimination(const ArmT& arm, F&& f) const {
    detail::visitAlternative(
        elimination_,
        [&](const auto& e) {
          using E = std::remove_const_t<std::remove_reference_t<decltype(e)>>;
          using Block = Eigen::Matrix<double, E::block, E::block>;
          f(e, Eigen::Map<const Block>(arm.lastLinkBlockInverse().data()));
        },
        alternatives());
  }
  template <class F>
  EIGEN_ALWAYS_INLINE void visitElimination(const ArmT& arm, F&& f) {
    detail::visitAlternative(
        elimination_,
        [&](auto& e) {
          using E = std::remove_reference_t<decltype(e)>;
          using Block = Eigen::Matrix<double, E::block, E::block>;
          f(e, Eigen::Map<const Block>(arm.lastLinkBlockInverse().data()));
        },
        alternatives());
  }
  /// f(start, std::integral_constant<int, K>) over [0, count) in chunks of K: all at once for a
  /// compile-time count, else 4, then 1.
  template <int Count, class F>
  static EIGEN_ALWAYS_INLINE void inChunks(Eigen::Index count, F&& f) {
    if constexpr (Count != Eigen::Dynamic) {
      static_cast<void>(count);
      f(Eigen::Index(0), std::integral_constant<int, Count>{});
    } else {
      Eigen::Index start = 0;
      for (; start + 4 <= count; start += 4) f(start, std::integral_constant<int, 4>{});
      for (; start < count; ++start) f(start, std::integral_constant<int, 1>{});
    }
  }

  std::conditional_t<eliminable,
                     detail::LastLinkElimination<(eliminable ? NC : 1), (eliminable ? S : 1), n>,
                     std::conditional_t<runTimeSizes, RunTime, std::monostate>>
      elimination_;
  SpdFactor<NC> full_;  // of B, when not eliminating
  bool eliminated_ = false, ok_ = false;
};

}  // namespace flexlink
