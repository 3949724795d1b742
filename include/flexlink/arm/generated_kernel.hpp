/// \file
/// Straight-line evaluation kernels for fixed arm sizes, generated from the symbolic expansion of
/// inertia_terms.hpp by src/tools/generate_kernels.cpp (the generated code is in
/// generated/kernels.hpp). Which coefficients of B(q) can be nonzero depends only on the sizes
/// (n, m_1..m_n), so the pattern is fixed at generation time and each Arm fills in its values at
/// setup. A kernel writes B (eq. 32) and the Christoffel pieces of h (eq. 26) with no index
/// lookups: plan::Kernel (evaluation_plan.hpp, plan_terms.hpp), the automatic plan's choice
/// when one exists for the arm's sizes.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace flexlink {

/// The sizes (n, m_1, ..., m_n) of a fixed-size arm, as a type.
template <int Links, int... ModesPerLink>
struct ArmSizes {};

/// Key of arms with any size known only at run time: no compile-time kernel (a DynamicArm
/// finds the kernel of its sizes at setup: generatedKernelIndex).
struct NoArmSizes {};

/// A list of ArmSizes (GeneratedKernelSizes: every size with a kernel).
template <class... Sizes>
struct ArmSizeList {};

/// The generated kernel of an arm size; this primary template says there is none.
/// A specialisation provides:
///   trigSize, terms       sizes of the angle buffer and number of structurally nonzero
///                         coefficients of B's upper triangle;
///   upper[t], basis[t]    the row-major upper-triangle entry and basis index of coefficient t;
///   angles(q, t)          the trigonometric part of the basis (1, cos, sin of the relative
///                         angle sums) into t[0..trigSize);
///   inertia(k, t, q, B)   B(q) from the coefficients k (Arm::kernelCoefficients()) and t;
///   bias(k, t, q, qd, h)  h(q, qd) = Bdot qd - 1/2 d(qd^T B qd)/dq (eq. 26) from k and t;
///   coriolis(k, t, q, qd, C)  the Coriolis matrix C = (Bdot + X - X^T) / 2, X = d(B qd)/dq
///                         (the Christoffel symbols of eq. 26 contracted with qd: C qd = h).
template <class Sizes>
struct GeneratedKernel {
  static constexpr bool available = false;
  static constexpr int terms = 0;
};

namespace detail {
template <int Links, int Modes, std::size_t... I>
ArmSizes<Links, (static_cast<void>(I), Modes)...> uniformArmSizes(std::index_sequence<I...>);

template <bool Fixed, int Links, int... Modes>
struct ArmSizesOf {
  using type = NoArmSizes;
};
template <int Links, int Modes>
struct ArmSizesOf<true, Links, Modes> {
  using type = decltype(uniformArmSizes<Links, Modes>(std::make_index_sequence<Links>{}));
};
template <int Links, int M0, int M1, int... Ms>
struct ArmSizesOf<true, Links, M0, M1, Ms...> {
  using type = ArmSizes<Links, M0, M1, Ms...>;
};
}  // namespace detail

}  // namespace flexlink

#include "flexlink/arm/generated/kernels.hpp"

namespace flexlink {
namespace detail {

template <int Links, int... Modes>
bool sameSizes(ArmSizes<Links, Modes...>, const std::vector<int>& modes) noexcept {
  const int fixed[] = {Modes...};
  if (static_cast<int>(modes.size()) != Links) return false;
  for (int i = 0; i < Links; ++i) {
    if (modes[static_cast<std::size_t>(i)] != fixed[i]) return false;
  }
  return true;
}

template <class... Sizes>
int generatedKernelIndex(ArmSizeList<Sizes...>, const std::vector<int>& modes) noexcept {
  int index = 0;
  const bool found = ((sameSizes(Sizes{}, modes) ? true : (++index, false)) || ...);
  return found ? index : -1;
}

template <class F, class... Sizes>
EIGEN_ALWAYS_INLINE bool visitGeneratedKernel(ArmSizeList<Sizes...>, int index, F&& f) {
  int i = 0;
  return ((i++ == index ? (f(static_cast<GeneratedKernel<Sizes>*>(nullptr)), true) : false) || ...);
}

}  // namespace detail

/// Position in GeneratedKernelSizes of the arm with these mode counts per link, or -1 if no
/// kernel was generated for them: how an arm whose sizes are known only at run time (DynamicArm)
/// finds its kernel, once at setup.
inline int generatedKernelIndex(const std::vector<int>& modes) noexcept {
  return detail::generatedKernelIndex(GeneratedKernelSizes{}, modes);
}

/// Calls f(static_cast<GeneratedKernel<S>*>(nullptr)) for the S at `index` of
/// GeneratedKernelSizes; false (f not called) for an index out of range.
template <class F>
EIGEN_ALWAYS_INLINE bool visitGeneratedKernel(int index, F&& f) {
  return detail::visitGeneratedKernel(GeneratedKernelSizes{}, index, f);
}

}  // namespace flexlink
