/// \file
/// B(q) and h(q, qd) by an evaluation plan (evaluation_plan.hpp): the one place that turns a
/// plan into calls of the kernel, composite bodies, the table or the nonlinear recursion.
#pragma once

#include <Eigen/Core>
#include <type_traits>

#include "flexlink/arm/arm_data.hpp"
#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/composite_dynamics.hpp"
#include "flexlink/arm/evaluation_plan.hpp"
#include "flexlink/arm/generated_kernel.hpp"
#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/inertia_basis.hpp"
#include "flexlink/arm/nonlinear_dynamics.hpp"
#include "flexlink/arm/table_dynamics.hpp"
#include "flexlink/core/inline.hpp"

namespace flexlink {
namespace detail {

/// Calls f(P{}) for the plan P that evaluates `arm` under `Plan`: Plan itself, or for
/// plan::Automatic the arm's choice (evaluation_plan.hpp). Only the plans an arm type can
/// meet are instantiated: for a fixed-size arm with a kernel, the kernel and the nonlinear
/// recursion; without one, composite bodies, the table and the recursion.
template <class Plan, class ArmT, class F>
EIGEN_ALWAYS_INLINE void visitPlan(const ArmT& arm, F&& f) {
  if constexpr (!std::is_same_v<Plan, plan::Automatic>) {
    f(Plan{});
  } else if (arm.usesRecursion()) {
    f(plan::Nonlinear{});
  } else if constexpr (ArmT::Kernel::available) {
    f(plan::Kernel{});  // (the kernel holds every coefficient of an arm of its sizes: Arm)
  } else {
    if constexpr (!ArmT::Traits::fixedSize) {
      if (arm.usesGeneratedKernel()) {
        f(plan::Kernel{});
        return;
      }
    }
    if (arm.usesCompositeBodies()) {
      f(plan::Composite{});
    } else {
      f(plan::Table{});
    }
  }
}

/// Calls f(kernel, coefficients) for the arm's generated kernel: `kernel` a null pointer of the
/// kernel's type (its functions are static), `coefficients` the arm's values for it. A fixed-size
/// arm's kernel is its type's; a DynamicArm's the one its sizes found at setup
/// (Arm::runTimeKernelIndex), the same code on run-time storage. Precondition:
/// arm.usesGeneratedKernel().
template <class ArmT, class F>
EIGEN_ALWAYS_INLINE void visitKernel(const ArmT& arm, F&& f) {
  static_assert(ArmT::Kernel::available || !ArmT::Traits::fixedSize,
                "plan::Kernel: no generated kernel for these fixed sizes (GeneratedKernelSizes)");
  eigen_assert(arm.usesGeneratedKernel());
  if constexpr (ArmT::Kernel::available) {
    f(static_cast<typename ArmT::Kernel*>(nullptr), arm.kernelCoefficients().data());
  } else if constexpr (!ArmT::Traits::fixedSize) {
    const double* coefficients = arm.runTimeKernelCoefficients().data();
    flexlink::visitGeneratedKernel(arm.runTimeKernelIndex(),
                                   [&](auto* kernel) { f(kernel, coefficients); });
  }
}

/// `x`, as an expression that depends on P: in visitPlan's generic lambda a branch for a plan
/// that the data has no storage for (detail::NoStorage) is then not compiled.
template <class P, class T>
constexpr T& dependentOn(T& x) noexcept {
  return x;
}

/// B(q) (WithInertia) and/or h(q, qd) without gravity (WithBias) by `Plan`, on scratch of the
/// call's own (which allocates for run-time sizes; ArmData's functions do not).
template <class Plan, bool WithInertia, bool WithBias, class ArmT, class DerivedQ, class DerivedV,
          class DerivedB>
void planTerms(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
               const Eigen::MatrixBase<DerivedV>& qd, Eigen::MatrixBase<DerivedB>& B,
               typename ArmT::Vector& h) noexcept(ArmT::Traits::fixedSize) {
  visitPlan<Plan>(arm, [&](auto chosen) {
    using P = decltype(chosen);
    if constexpr (std::is_same_v<P, plan::Nonlinear>) {
      nonlinearTerms<WithInertia, WithBias>(arm, q, qd, {}, B, h);
    } else if constexpr (std::is_same_v<P, plan::Kernel>) {
      visitKernel(arm, [&](auto* kernel, const double* k) {
        using K = std::remove_pointer_t<decltype(kernel)>;
        double trig[K::trigSize];
        K::angles(q, trig);
        if constexpr (WithInertia) K::inertia(k, trig, q, B);
        if constexpr (WithBias) K::bias(k, trig, q, qd, h);
      });
    } else if constexpr (std::is_same_v<P, plan::Composite>) {
      compositeTerms<WithInertia, WithBias>(arm, q, qd, B, h);
    } else {
      const InertiaBasis<ArmT> basis(arm, q);
      if constexpr (WithInertia) assembleInertia(arm, basis, B);
      if constexpr (WithBias) tableBias(arm, basis, q, qd, h);
    }
  });
}

/// B(q) into data.B (WithInertia) and/or h(q, qd) + g(q) into data.h (WithBias) by the data's
/// plan, on its scratch (allocates nothing). `basis`, if given, is the first-order model's basis
/// at q (e.g. computed for the derivatives), which the table and the kernel then reuse; composite
/// bodies do not need it.
/// With Factor, a plan that can factorise B before h is formed (the kernel: the divisions
/// overlap h) does so into data.factor and returns true; false otherwise.
template <bool WithInertia, bool WithBias, bool Factor = false, class ArmT, class Plan,
          class DerivedQ, class DerivedV>
EIGEN_ALWAYS_INLINE bool planTermsInto(const ArmT& arm, ArmData<ArmT, Plan>& data,
                                       const Eigen::MatrixBase<DerivedQ>& q,
                                       const Eigen::MatrixBase<DerivedV>& qd,
                                       const InertiaBasis<ArmT>* basis = nullptr) noexcept {
  eigen_assert(q.size() == arm.coordinates() && qd.size() == arm.coordinates());
  eigen_assert(data.B.rows() == arm.coordinates() && data.h.size() == arm.coordinates());
  auto& B = data.B;
  auto& h = data.h;
  bool factored = false;
  const auto table = [&] {
    if (!basis) {
      data.basis.compute(arm, q);
      basis = &data.basis;
    }
    if constexpr (WithInertia) assembleInertia(arm, *basis, B);
    if constexpr (WithBias) {
      typename ArmT::Matrix& unused = B;  // (no Bdot requested)
      tableVelocityTerms<true, false>(arm, *basis, q, qd, data.velocity, h, unused);
    }
  };
  visitPlan<Plan>(arm, [&](auto chosen) FLEXLINK_INLINE_LAMBDA {
    using P = decltype(chosen);
    if constexpr (std::is_same_v<P, plan::Nonlinear>) {
      // one recursion for B, h and gravity (as a base acceleration -g)
      auto& recursion = dependentOn<P>(data).nonlinear;
      eigen_assert(recursion && "ArmData made for this arm");
      nonlinearTerms<WithInertia, WithBias>(arm, *recursion, q, qd, -arm.gravity(), B, h);
      return;
    } else if constexpr (std::is_same_v<P, plan::Kernel>) {
      visitKernel(arm, [&](auto* kernel, const double* k) {
        using K = std::remove_pointer_t<decltype(kernel)>;
        double angles[K::trigSize];  // (the basis's trig has the kernel's layout)
        const double* trig = basis ? basis->trig.data() : angles;
        if (!basis) K::angles(q, angles);
        // run-time storage written as the kernel's fixed size
        eigen_assert(B.rows() == K::coordinates && h.size() == K::coordinates);
        using FixedB = Eigen::Matrix<double, K::coordinates, K::coordinates>;
        using FixedH = Eigen::Matrix<double, K::coordinates, 1>;
        Eigen::Map<FixedB> fixedB(B.data());
        Eigen::Map<FixedH> fixedH(h.data());
        if constexpr (WithInertia) K::inertia(k, trig, q, fixedB);
        if constexpr (WithInertia && Factor) {
          data.factor.factor(arm, B);  // B only: its divisions overlap h
          factored = true;
        }
        if constexpr (WithBias) K::bias(k, trig, q, qd, fixedH);
      });
    } else if constexpr (std::is_same_v<P, plan::Composite>) {
      auto& composite = dependentOn<P>(data).composite;
      eigen_assert(composite && "ArmData made for this arm");
      compositeTerms<WithInertia, WithBias>(arm, *composite, q, qd, B, h);
    } else {
      table();
    }
    if constexpr (WithBias) {
      if (arm.hasGravity()) {
        data.moments.compute(arm, q);
        firstOrderGravity(arm, data.moments, data.g);
        h += data.g;
      }
    }
  });
  return factored;
}

}  // namespace detail
}  // namespace flexlink
