/// \file
/// Evaluation plans: how B(q) and h(q, qd) are computed, as types chosen at compile time. A
/// workspace carries its plan (ArmData<ArmT, Plan>, createData<Plan>(arm)), checked against the
/// arm once at setup; the by-value functions (inertia(arm, q), ...) use plan::Automatic. Every
/// plan gives the same B and h to rounding (test_generated_kernels, test_composite); they
/// differ in cost per size (docs/performance.md).
#pragma once

#include <string>
#include <type_traits>

#include "flexlink/core/exception.hpp"

namespace flexlink {
namespace plan {

/// The arm's own choice at setup: the nonlinear recursion for a nonlinear arm; for the
/// first-order model the generated kernel of the arm's sizes if there is one, else composite
/// bodies if the coefficient table has more than Arm::compositeTermsPerCoordinate terms per
/// coordinate, else the table (Arm::usesGeneratedKernel, Arm::usesCompositeBodies). A
/// fixed-size arm with a kernel compiles only the kernel and the nonlinear recursion.
struct Automatic {
  static constexpr const char* name = "Automatic";
};
/// The straight-line kernel of the arm's sizes (generated_kernel.hpp), first-order model.
struct Kernel {
  static constexpr const char* name = "Kernel";
};
/// The recursion over composite bodies (composite_dynamics.hpp), first-order model.
struct Composite {
  static constexpr const char* name = "Composite";
};
/// The coefficient table's basis (inertia_table.hpp, table_dynamics.hpp), first-order model.
struct Table {
  static constexpr const char* name = "Table";
};
/// The recursion of the nonlinear model (nonlinear_dynamics.hpp).
struct Nonlinear {
  static constexpr const char* name = "Nonlinear";
};

}  // namespace plan

template <class Plan>
inline constexpr bool isEvaluationPlan =
    std::is_same_v<Plan, plan::Automatic> || std::is_same_v<Plan, plan::Kernel> ||
    std::is_same_v<Plan, plan::Composite> || std::is_same_v<Plan, plan::Table> ||
    std::is_same_v<Plan, plan::Nonlinear>;

/// Why `Plan` cannot evaluate `arm` (empty if it can).
template <class Plan, class ArmT>
std::string planMismatch(const ArmT& arm) {
  static_assert(isEvaluationPlan<Plan>, "Plan: one of the types in flexlink::plan");
  if constexpr (std::is_same_v<Plan, plan::Nonlinear>) {
    return arm.usesRecursion() ? "" : "the arm's model is first order (ArmParameters::model)";
  } else if constexpr (!std::is_same_v<Plan, plan::Automatic>) {
    if (arm.usesRecursion()) return "it evaluates the first-order model only";
    if constexpr (std::is_same_v<Plan, plan::Kernel>) {
      if (!arm.usesGeneratedKernel()) return "no generated kernel for an arm of these sizes";
    }
  }
  return "";
}

/// Throws InvalidParameter ("plan Kernel: ...") if `Plan` cannot evaluate `arm`.
template <class Plan, class ArmT>
void requirePlan(const ArmT& arm) {
  if constexpr (std::is_same_v<Plan, plan::Automatic>) return;  // (serves every arm)
  const std::string why = planMismatch<Plan>(arm);
  if (!why.empty()) throw InvalidParameter(std::string("plan ") + Plan::name + ": " + why);
}

}  // namespace flexlink
