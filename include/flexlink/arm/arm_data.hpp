/// \file
/// ArmData: the workspace of the evaluation algorithms, apart from the model (Arm holds the
/// constants, ArmData what a call computes), in the style of Pinocchio's Model / Data, with the
/// evaluation plan as a type (evaluation_plan.hpp). Sized once by createData<Plan>(arm), which
/// checks that the plan can evaluate the arm; forwardDynamics(arm, data, q, qd, u),
/// inertia(arm, data, q), nonlinearEffects(arm, data, q, qd) and inverseDynamics(arm, data, q,
/// qd, qdd) then reuse it, leave B, h + g and the factorisation of B for the caller, and
/// allocate nothing, also for DynamicArm (both models).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <type_traits>

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/composite_dynamics.hpp"
#include "flexlink/arm/evaluation_plan.hpp"
#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/inertia_basis.hpp"
#include "flexlink/arm/inertia_factor.hpp"
#include "flexlink/arm/nonlinear_dynamics.hpp"

namespace flexlink {

namespace detail {
/// Whether ArmData<ArmT, Plan> may evaluate by composite bodies / the nonlinear recursion
/// (visitPlan's choices): a fixed-size arm with a kernel never takes composite bodies under
/// plan::Automatic, so its data keeps no storage for them.
template <class ArmT, class Plan>
inline constexpr bool mayUseComposite = std::is_same_v<Plan, plan::Composite> ||
                                        (std::is_same_v<Plan, plan::Automatic> &&
                                         !ArmT::Kernel::available);
template <class Plan>
inline constexpr bool mayUseNonlinear =
    std::is_same_v<Plan, plan::Nonlinear> || std::is_same_v<Plan, plan::Automatic>;
/// The storage of an algorithm the plan never runs.
struct NoStorage {};
}  // namespace detail

/// \tparam ArmT the arm type
/// \tparam Plan how B and h are evaluated (flexlink::plan; Automatic: the arm's choice)
template <class ArmT, class Plan = plan::Automatic>
struct ArmData {
  using Vector = typename ArmT::Vector;
  using Matrix = typename ArmT::Matrix;
  using EvaluationPlan = Plan;
  static_assert(isEvaluationPlan<Plan>, "Plan: one of the types in flexlink::plan");
  static_assert(!std::is_same_v<Plan, plan::Kernel> || ArmT::Kernel::available ||
                    !ArmT::Traits::fixedSize,
                "plan::Kernel: no generated kernel for these fixed sizes (GeneratedKernelSizes)");

  /// Sized for `arm` (the only allocation for run-time sizes). Use with that arm only. Throws
  /// InvalidParameter if `Plan` cannot evaluate it (e.g. plan::Kernel for sizes without one).
  explicit ArmData(const ArmT& arm)
      : B(arm.coordinates(), arm.coordinates()),
        h(arm.coordinates()),
        g(arm.coordinates()),
        qdd(arm.coordinates()),
        tau(arm.coordinates()),
        factor(arm),
        basis(arm),
        velocity(arm),
        moments(arm) {
    requirePlan<Plan>(arm);
    constexpr bool automatic = std::is_same_v<Plan, plan::Automatic>;
    if constexpr (detail::mayUseComposite<ArmT, Plan>) {
      if (!automatic || arm.usesCompositeBodies()) composite.emplace(arm);
    }
    if constexpr (detail::mayUseNonlinear<Plan>) {
      if (!automatic || arm.usesRecursion()) nonlinear.emplace(arm);
    }
  }

  Matrix B;                    ///< B(q) of the last call (symmetric, full)
  Vector h;                    ///< h(q, qd) + g(q) of the last call (Pinocchio's "nle")
  Vector g;                    ///< scratch of g(q), first-order model with gravity
  Vector qdd;                  ///< the last forward dynamics result
  Vector tau;                  ///< the last inverse dynamics result
  InertiaFactor<ArmT> factor;  ///< factorisation of B: factor.solveInPlace(arm, x) gives B^-1 x

  detail::InertiaBasis<ArmT> basis;        ///< the table's basis at q (first-order model)
  detail::VelocityScratch<ArmT> velocity;  ///< the table's velocity-term scratch
  detail::FirstMomentTerms<ArmT> moments;  ///< first-moment terms at q (gravity)
  /// the composite-body evaluation's scratch, for arms that use it when the data is created
  /// (none in the type if the plan never uses it)
  std::conditional_t<detail::mayUseComposite<ArmT, Plan>,
                     std::optional<detail::CompositeScratch<ArmT>>, detail::NoStorage>
      composite;
  /// the nonlinear model's recursion storage, for nonlinear arms (likewise)
  std::conditional_t<detail::mayUseNonlinear<Plan>, std::optional<detail::NonlinearWorkspace<ArmT>>,
                     detail::NoStorage>
      nonlinear;
};

/// The workspace of `arm` for `Plan` (crocoddyl's createData()); throws InvalidParameter if
/// the plan cannot evaluate the arm.
template <class Plan = plan::Automatic, class ArmT>
ArmData<ArmT, Plan> createData(const ArmT& arm) {
  return ArmData<ArmT, Plan>(arm);
}

}  // namespace flexlink
