/// \file
/// Forward dynamics in two parts, for an arm evaluated by its generated kernel (fixed sizes,
/// first-order model): the terms of the position alone (the kernel's trigonometry, B(q)
/// factorised, g(q)), and what the rates add (h(q, qd), the right-hand side of eq. 25, the
/// solve). An integrator that knows a stage's position before the rates of the stage before it
/// (RK4: the position of stage s + 1 needs the rates of stage s - 1 only) forms the first part
/// there, off the serial chain rates -> h -> solve -> rates (simulate/rk4.hpp). Together the two
/// parts are forwardDynamicsInto's arithmetic, operation for operation.
#pragma once

#include <Eigen/Core>
#include <array>
#include <type_traits>

#include "flexlink/arm/arm_data.hpp"
#include "flexlink/arm/evaluation_plan.hpp"
#include "flexlink/arm/forward_dynamics.hpp"
#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/inertia_factor.hpp"

namespace flexlink::detail {

/// Whether forward dynamics by ArmData<ArmT, Plan> may be split into PositionTerms and the rate
/// part: a fixed-size arm with a generated kernel, under plan::Kernel or plan::Automatic (for
/// the first-order model: splitsForwardDynamics decides at run time).
template <class ArmT, class Plan>
inline constexpr bool hasPositionTerms = ArmT::Traits::fixedSize&& ArmT::Kernel::available &&
                                         (std::is_same_v<Plan, plan::Automatic> ||
                                          std::is_same_v<Plan, plan::Kernel>);

/// Whether `arm` is evaluated by its kernel under Plan, so that its forward dynamics splits.
template <class Plan, class ArmT>
bool splitsForwardDynamics(const ArmT& arm) noexcept {
  if constexpr (hasPositionTerms<ArmT, Plan>) {
    return std::is_same_v<Plan, plan::Kernel> || !arm.usesRecursion();
  } else {
    return false;
  }
}

/// The terms of forward dynamics at the position q.
template <class ArmT>
struct PositionTerms {
  explicit PositionTerms(const ArmT& arm) : factor(arm) {}
  typename ArmT::Vector q = ArmT::Vector::Zero();     ///< the position
  std::array<double, ArmT::Kernel::trigSize> trig{};  ///< the kernel's trigonometry at q
  InertiaFactor<ArmT> factor;                         ///< of B(q)
  typename ArmT::Vector g = ArmT::Vector::Zero();     ///< g(q), with gravity
};

/// p's terms at p.q (B(q) is formed in data.B).
template <class ArmT, class Plan>
EIGEN_ALWAYS_INLINE void computePositionTerms(const ArmT& arm, ArmData<ArmT, Plan>& data,
                                              PositionTerms<ArmT>& p) noexcept {
  using K = typename ArmT::Kernel;
  K::angles(p.q, p.trig.data());
  K::inertia(arm.kernelCoefficients().data(), p.trig.data(), p.q, data.B);
  p.factor.factor(arm, data.B);
  if (arm.hasGravity()) {
    data.moments.compute(arm, p.q);
    firstOrderGravity(arm, data.moments, p.g);
  }
}

/// data.h <- h(q, qd) + g(q) at p's position.
template <class ArmT, class Plan, class DerivedV>
EIGEN_ALWAYS_INLINE void rateTerms(const ArmT& arm, ArmData<ArmT, Plan>& data,
                                   const PositionTerms<ArmT>& p,
                                   const Eigen::MatrixBase<DerivedV>& qd) noexcept {
  using K = typename ArmT::Kernel;
  K::bias(arm.kernelCoefficients().data(), p.trig.data(), p.q, qd, data.h);
  if (arm.hasGravity()) data.h += p.g;
}

/// qdd <- B^-1 (Q u - h - K q - D qd - g) from p and data.h (rateTerms); false (qdd all NaN) if
/// B(q) is not positive definite.
template <class ArmT, class Plan, class DerivedV, class DerivedU>
EIGEN_ALWAYS_INLINE bool solveFromTerms(const ArmT& arm, const ArmData<ArmT, Plan>& data,
                                        const PositionTerms<ArmT>& p,
                                        const Eigen::MatrixBase<DerivedV>& qd,
                                        const Eigen::MatrixBase<DerivedU>& u,
                                        typename ArmT::Vector& qdd) noexcept {
  appliedForces(arm, data.h, p.q, qd, u, qdd);
  p.factor.solveInPlace(arm, qdd);
  return p.factor.ok();
}

}  // namespace flexlink::detail
