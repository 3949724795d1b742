/// \file
/// ArmTraits<Links, Modes...>: the sizes of an arm (links, coordinates, basis and table sizes)
/// and its fixed-size Eigen types, known at compile time for fixed arms.
#pragma once

#include <Eigen/Core>
#include <complex>

#include "flexlink/arm/generated_kernel.hpp"

namespace flexlink {

namespace detail {
template <int Links, int... Modes>
constexpr int coordinateCount() {
  static_assert(sizeof...(Modes) >= 1, "Arm needs a mode count (uniform) or one per link");
  static_assert(sizeof...(Modes) == 1 || Links == Eigen::Dynamic ||
                    static_cast<int>(sizeof...(Modes)) == Links,
                "Arm<Links, Modes...>: give one uniform mode count or one count per link");
  if (Links == Eigen::Dynamic) return Eigen::Dynamic;
  constexpr int counts[] = {Modes...};
  int total = Links;
  for (int i = 0; i < Links; ++i) {
    const int m = counts[sizeof...(Modes) == 1 ? 0 : i];
    if (m == Eigen::Dynamic) return Eigen::Dynamic;
    total += m;
  }
  return total;
}
constexpr int plusOne(int n) { return n == Eigen::Dynamic ? Eigen::Dynamic : n + 1; }
constexpr int trigSize(int links) {
  return links == Eigen::Dynamic ? Eigen::Dynamic : 1 + links * (links - 1);
}
constexpr int padToPacket(int size) { return (size + 7) / 8 * 8; }
constexpr int basisSize(int links, int coordinates) {
  return (links == Eigen::Dynamic || coordinates == Eigen::Dynamic)
             ? Eigen::Dynamic
             : trigSize(links) * (1 + coordinates - links);
}
}  // namespace detail

/// Sizes and fixed-size Eigen types of an arm: n links, N = n + sum(m_i) coordinates
/// q = (theta_1..theta_n, delta_11..delta_1m1, ..., delta_n1..delta_nmn) (eq. 25).
template <int Links, int... Modes>
struct ArmTraits {
  static constexpr int links = Links;
  static constexpr int coordinates = detail::coordinateCount<Links, Modes...>();
  /// The n + 1 joint points r_1..r_{n+1} (the tip is r_{n+1}); `links` joints carry angles.
  static constexpr int jointPoints = detail::plusOne(Links);
  /// Whether every size is a compile-time constant: the by-value evaluation functions then
  /// allocate nothing and are noexcept; for run-time sizes they allocate (and may throw
  /// std::bad_alloc), and the ArmData overloads are the allocation-free, noexcept path.
  static constexpr bool fixedSize = coordinates != Eigen::Dynamic;

  using Vector = Eigen::Matrix<double, coordinates, 1>;            ///< q, qd, qdd, h
  using Matrix = Eigen::Matrix<double, coordinates, coordinates>;  ///< B, C, K, D
  using JointVector = Eigen::Matrix<double, links, 1>;             ///< u
  using InputMatrix = Eigen::Matrix<double, coordinates, links>;   ///< Q
  using TipJacobian = Eigen::Matrix<double, 2, coordinates>;       ///< d r_{n+1} / dq
  using JointPositions = Eigen::Matrix<double, 2, jointPoints>;    ///< r_1..r_{n+1}
  using AngleTable =
      Eigen::Matrix<double, jointPoints, jointPoints>;  ///< cos/sin(Theta_v - Theta_u)
  using ThetaVector = Eigen::Matrix<double, jointPoints, 1>;
  /// (1, cos phi_p, sin phi_p, ...) over the link pairs, and the basis of inertia_table.hpp.
  using TrigVector = Eigen::Matrix<double, detail::trigSize(Links), 1>;
  using BasisVector = Eigen::Matrix<double, detail::basisSize(Links, coordinates), 1>;
  /// Entries of the upper triangle of B, row by row.
  static constexpr int upperEntries =
      coordinates == Eigen::Dynamic ? Eigen::Dynamic : coordinates * (coordinates + 1) / 2;
  /// (n, m_1..m_n) as a type, the key of the generated kernel (NoArmSizes if any is dynamic).
  using Sizes = typename detail::ArmSizesOf<coordinates != Eigen::Dynamic, Links, Modes...>::type;
  /// Small fixed-size arms without a generated kernel evaluate the table (plan::Table) as one
  /// dense product (coefficients x basis), which Eigen vectorises; others use the sparse (CSR)
  /// table. (Sizes with a kernel keep only the CSR table, for plan::Table.)
  static constexpr bool denseTable = upperEntries != Eigen::Dynamic &&
                                     detail::basisSize(Links, coordinates) != Eigen::Dynamic &&
                                     upperEntries * detail::basisSize(Links, coordinates) <= 4096 &&
                                     !GeneratedKernel<Sizes>::available;
  using UpperVector = Eigen::Matrix<double, upperEntries, 1>;
  /// Row counts padded to whole SIMD packets (8 doubles), so the column combinations of
  /// dynamics.hpp run on full packets with no remainder.
  static constexpr int paddedUpper = denseTable ? detail::padToPacket(upperEntries) : 0;
  using PaddedUpperVector = Eigen::Matrix<double, paddedUpper, 1>;
  /// (upper entry, basis), zero-padded rows, and the indices of its nonzero columns.
  using DenseTable =
      Eigen::Matrix<double, paddedUpper, denseTable ? detail::basisSize(Links, coordinates) : 0>;
  using DenseColumns =
      Eigen::Matrix<int, denseTable ? detail::basisSize(Links, coordinates) : 0, 1>;

  /// First moment P(q) of the arm over (e^{i Theta_k}) x (1, delta) (inertia_terms.hpp).
  static constexpr int deflections =
      coordinates == Eigen::Dynamic ? Eigen::Dynamic : coordinates - links;
  using FirstMomentTable = Eigen::Matrix<std::complex<double>, links, detail::plusOne(deflections)>;

  /// The mode count of link i (0-based), or Eigen::Dynamic.
  static constexpr int modesOf(int i) {
    constexpr int counts[] = {Modes...};
    return counts[sizeof...(Modes) == 1 ? 0 : i];
  }

  /// Size of the block of B over the last link's coordinates (theta_n, delta_n1..delta_nm),
  /// which the first-order model makes constant; forward dynamics eliminates it with its inverse
  /// computed at setup (dynamics.hpp). Eigen::Dynamic for arms sized at run time.
  static constexpr int lastLinkBlock =
      (coordinates == Eigen::Dynamic ||
       modesOf(links == Eigen::Dynamic ? 0 : links - 1) == Eigen::Dynamic)
          ? Eigen::Dynamic
          : 1 + modesOf(links == Eigen::Dynamic ? 0 : links - 1);
  using LastLinkBlock = Eigen::Matrix<double, lastLinkBlock, lastLinkBlock>;
};

}  // namespace flexlink
