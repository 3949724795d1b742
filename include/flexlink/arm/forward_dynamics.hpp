/// \file
/// Forward dynamics qdd = B^-1 (Q u - h - K q - D qd - g) (eq. 25 with gravity.hpp's g): by
/// value, into an output, or through an ArmData workspace (arm_data.hpp) that keeps B, h and the
/// factorisation and allocates nothing after setup, also for DynamicArm.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <string>
#include <type_traits>

#include "flexlink/arm/arm_data.hpp"
#include "flexlink/arm/inertia_factor.hpp"
#include "flexlink/arm/plan_terms.hpp"

namespace flexlink {

namespace detail {

/// Overwrites b with B^-1 b (InertiaFactor: the last link's constant block eliminated for fixed
/// sizes). False, and NaN, if B is not positive definite.
template <class ArmT>
bool solveInertiaInPlace(const ArmT& arm, const typename ArmT::Matrix& B,
                         typename ArmT::Vector& b) noexcept {
  InertiaFactor<ArmT> factor;
  factor.factor(arm, B);
  factor.solveInPlace(arm, b);
  return factor.ok();
}

/// out <- Q u - h - K q - D qd, with h holding h + g (the right-hand side of eq. 25).
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
EIGEN_ALWAYS_INLINE void appliedForces(const ArmT& arm, const typename ArmT::Vector& h,
                                       const Eigen::MatrixBase<DerivedQ>& q,
                                       const Eigen::MatrixBase<DerivedV>& qd,
                                       const Eigen::MatrixBase<DerivedU>& u,
                                       typename ArmT::Vector& out) noexcept {
  out = -h - arm.stiffness().cwiseProduct(q) - arm.dampingDiagonal().cwiseProduct(qd);
  if constexpr (ArmT::Traits::links != Eigen::Dynamic) {
    out.template head<ArmT::Traits::links>() += u;  // (a run-time length costs a loop here)
  } else {
    out.head(arm.links()) += u;
  }
}

/// qdd = B^-1 (Q u - h - K q - D qd - g) into data.qdd by the data's plan, leaving B(q), h + g
/// and the factorisation of B in `data` for further solves; false (and qdd all NaN) if B(q) is
/// not positive definite. `basis`: as for planTermsInto. Allocates nothing (both models, fixed
/// and run-time sizes).
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedU>
EIGEN_ALWAYS_INLINE bool forwardDynamicsInto(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                                             const Eigen::MatrixBase<DerivedV>& qd,
                                             const Eigen::MatrixBase<DerivedU>& u,
                                             ArmData<ArmT, Plan>& data,
                                             const InertiaBasis<ArmT>* basis = nullptr) noexcept {
  eigen_assert(u.size() == arm.links() && data.qdd.size() == arm.coordinates());
  const bool factored = planTermsInto<true, true, true>(arm, data, q, qd, basis);
  auto& qdd = data.qdd;
  appliedForces(arm, data.h, q, qd, u, qdd);
  // (nonlinear model: B is not positive definite only if the Jacobians lose rank)
  if (!factored) data.factor.factor(arm, data.B);
  data.factor.solveInPlace(arm, qdd);
  return data.factor.ok();
}

}  // namespace detail

/// Forward dynamics qdd = B^-1 (Q u - h - K q - D qd - g), B^-1 by InertiaFactor (the last
/// link's constant block eliminated, then L D L^T or cofactors); all NaN if B(q) is not positive
/// definite (e.g. deflections far outside the first-order model's range; the overload with an
/// output argument returns that as its status), which the integrators report by name.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
typename ArmT::Vector forwardDynamics(
    const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
    const Eigen::MatrixBase<DerivedU>& u) noexcept(ArmT::Traits::fixedSize) {
  ArmData<ArmT> data(arm);
  detail::forwardDynamicsInto(arm, q, qd, u, data);
  return data.qdd;
}

/// Forward dynamics into `qdd`; returns false (qdd all NaN) if B(q) is not positive definite.
template <class ArmT, class DerivedQ, class DerivedV, class DerivedU>
bool forwardDynamics(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q,
                     const Eigen::MatrixBase<DerivedV>& qd, const Eigen::MatrixBase<DerivedU>& u,
                     typename ArmT::Vector& qdd) noexcept(ArmT::Traits::fixedSize) {
  ArmData<ArmT> data(arm);
  const bool ok = detail::forwardDynamicsInto(arm, q, qd, u, data);
  qdd = data.qdd;
  return ok;
}

/// Forward dynamics through a workspace (createData<Plan>(arm)) by its plan: the result in
/// data.qdd, and B(q), h + g and the factorisation of B left in `data`; returns false (qdd all
/// NaN) if B(q) is not positive definite. Allocates nothing, also for DynamicArm (both models).
template <class ArmT, class Plan, class DerivedQ, class DerivedV, class DerivedU>
bool forwardDynamics(const ArmT& arm, ArmData<ArmT, Plan>& data,
                     const Eigen::MatrixBase<DerivedQ>& q, const Eigen::MatrixBase<DerivedV>& qd,
                     const Eigen::MatrixBase<DerivedU>& u) noexcept {
  return detail::forwardDynamicsInto(arm, q, qd, u, data);
}

namespace detail {
/// The reason appended to an integration failure at a state where B is not positive definite.
template <class ArmT>
const char* indefiniteInertiaReason(const ArmT& arm) noexcept {
  return arm.usesRecursion() ? ": B(q) is singular there (a link Jacobian lost rank)"
                             : ": deflections too large for the first-order model (try model: "
                               "nonlinear for moderate deflections, geometrically_exact for "
                               "large ones)";
}
/// Largest tip deflection relative to the link length, max |y_i(l_i)| / l_i, beyond which the
/// first-order model's failure message suggests only the geometrically exact model, not the
/// nonlinear one first (docs/models.md, "Which model"). Where the first-order model fails the
/// deflections are still growing (Fig. 9: 0.10 of the length at 0.2 N m, where the nonlinear
/// model stays within millimetres of the exact one; 0.12 at 1.0 N m, where it ends decimetres
/// off), so the limit is low.
inline constexpr double nonlinearModelDeflectionLimit = 0.1;
/// The same reason at the state q where B lost definiteness: the first-order model's names the
/// model that fits the deflections there.
template <class ArmT, class DerivedQ>
std::string indefiniteInertiaReason(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) {
  if (arm.usesRecursion()) return indefiniteInertiaReason(arm);
  double largest = 0.0;
  for (int i = 0; i < arm.links(); ++i) {
    double y = 0.0;
    for (int j = 0; j < arm.modes(i); ++j) {
      y += arm.tipValues()(arm.offset(i) + j) * q(arm.offset(i) + j);
    }
    largest = std::max(largest, std::abs(y) / arm.link(i).length);
  }
  std::string out = ": deflections too large for the first-order model (largest tip deflection " +
                    std::to_string(largest) + " of its link's length; try model: ";
  out += largest <= nonlinearModelDeflectionLimit ? "nonlinear, or geometrically_exact)"
                                                  : "geometrically_exact)";
  return out;
}
}  // namespace detail

}  // namespace flexlink
