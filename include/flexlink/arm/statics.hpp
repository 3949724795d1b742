/// \file
/// Static equilibria of eq. (25) with gravity: K q + g(q) = Q u (qd = qdd = 0), by Newton's
/// method on the residual R(q) = K q + g(q) - Q u with the exact Jacobian K + dg/dq.
#pragma once

#include <Eigen/Core>
#include <Eigen/QR>
#include <cmath>
#include <string>

#include "flexlink/arm/gravity.hpp"
#include "flexlink/core/exception.hpp"

namespace flexlink {

/// Newton iteration controls: stop when max |R| <= tolerance * (scale of the forces).
struct NewtonOptions {
  double tolerance = 1e-12;
  int maxIterations = 50;
};

/// An equilibrium (q, u) and how it was found.
template <class ArmT>
struct StaticEquilibrium {
  typename ArmT::Vector q;
  typename ArmT::JointVector u;
  int iterations = 0;
  double residual = 0.0;  ///< max |K q + g(q) - Q u| at the solution [N or N m]
};

/// Stiffness of the static forces K q + g(q) at q: K + dg/dq (N x N, symmetric).
template <class ArmT, class DerivedQ>
typename ArmT::Matrix staticStiffness(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) {
  typename ArmT::Matrix J = gravityStiffness(arm, q);
  J.diagonal() += arm.stiffness();
  return J;
}

namespace detail {

template <class ArmT>
typename ArmT::Vector staticResidual(const ArmT& arm, const typename ArmT::Vector& q,
                                     const typename ArmT::JointVector& u, double* scale) {
  const typename ArmT::Vector Kq = arm.stiffness().cwiseProduct(q);
  const typename ArmT::Vector g = generalizedGravity(arm, q);
  typename ArmT::Vector R = Kq + g;
  R.head(arm.links()) -= u;
  if (scale) {
    *scale = std::max({Kq.cwiseAbs().maxCoeff(), g.cwiseAbs().maxCoeff(),
                       u.size() ? u.cwiseAbs().maxCoeff() : 0.0, 1e-300});
  }
  return R;
}

/// max |v_k| for k >= first (a plain loop: GCC 12 misreads vectorised tails of fixed vectors).
template <class Vector>
double maxAbsFrom(const Vector& v, int first) noexcept {
  double m = 0.0;
  for (int k = first; k < v.size(); ++k) m = std::max(m, std::abs(v(k)));
  return m;
}

/// Newton on the coordinates [first, N) of q with u fixed; backtracking halves the step
/// until max |R| decreases.
template <class ArmT>
StaticEquilibrium<ArmT> newtonEquilibrium(const ArmT& arm, typename ArmT::Vector q,
                                          const typename ArmT::JointVector& u, int first,
                                          const NewtonOptions& options) {
  const int N = arm.coordinates(), size = N - first;
  StaticEquilibrium<ArmT> out;
  out.u = u;
  double scale = 0.0;
  typename ArmT::Vector R = staticResidual(arm, q, u, &scale);
  double norm = maxAbsFrom(R, first);
  for (; out.iterations < options.maxIterations && norm > options.tolerance * scale;
       ++out.iterations) {
    const typename ArmT::Matrix J = staticStiffness(arm, q);
    const Eigen::MatrixXd block = J.bottomRightCorner(size, size);
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(block);
    if (qr.rank() < size) {
      throw NumericalFailure("static equilibrium: the stiffness K + dg/dq is singular (rank " +
                             std::to_string(qr.rank()) + " of " + std::to_string(size) +
                             "): no isolated equilibrium, e.g. a free joint without gravity");
    }
    Eigen::VectorXd rhs(size);
    for (int k = 0; k < size; ++k) rhs(k) = R(first + k);
    const Eigen::VectorXd step = qr.solve(rhs);
    double lambda = 1.0, trialNorm = 0.0;
    typename ArmT::Vector trial = q;
    for (int halving = 0; halving < 30; ++halving, lambda *= 0.5) {
      trial = q;
      for (int k = 0; k < size; ++k) trial(first + k) -= lambda * step(k);
      R = staticResidual(arm, trial, u, &scale);
      trialNorm = maxAbsFrom(R, first);
      if (trialNorm < norm) break;
    }
    q = trial;
    norm = trialNorm;
  }
  if (!(norm <= options.tolerance * scale)) {
    throw NumericalFailure("static equilibrium: Newton stopped after " +
                           std::to_string(out.iterations) + " iterations at residual " +
                           formatValue(norm) + " (scale " + formatValue(scale) + ")");
  }
  out.q = q;
  out.residual = staticResidual(arm, q, out.u, nullptr).cwiseAbs().maxCoeff();
  return out;
}

}  // namespace detail

/// The arm held at joint angles theta (n entries) under gravity: deflections delta with
/// K delta + g_delta(theta, delta) = 0 and the holding torques u = g_theta(theta, delta).
template <class ArmT, class DerivedT>
StaticEquilibrium<ArmT> holdingEquilibrium(const ArmT& arm,
                                           const Eigen::MatrixBase<DerivedT>& theta,
                                           const NewtonOptions& options = {}) {
  detail::requireSize("theta", static_cast<long>(theta.size()), arm.links());
  const int n = arm.links();
  typename ArmT::Vector q = ArmT::Vector::Zero(arm.coordinates());
  q.head(n) = theta;
  const typename ArmT::JointVector zero = ArmT::JointVector::Zero(n);
  StaticEquilibrium<ArmT> eq = detail::newtonEquilibrium(arm, q, zero, n, options);
  const typename ArmT::Vector forces =
      arm.stiffness().cwiseProduct(eq.q) + generalizedGravity(arm, eq.q);
  eq.u = forces.head(n);
  eq.residual = detail::staticResidual(arm, eq.q, eq.u, nullptr).cwiseAbs().maxCoeff();
  return eq;
}

/// The rest configuration under constant joint torques u with the joints free: Newton on all
/// of q from `start`. Throws NumericalFailure if the Jacobian is singular (no gravity) or
/// Newton does not converge.
template <class ArmT, class DerivedU, class DerivedQ>
StaticEquilibrium<ArmT> staticEquilibrium(const ArmT& arm, const Eigen::MatrixBase<DerivedU>& u,
                                          const Eigen::MatrixBase<DerivedQ>& start,
                                          const NewtonOptions& options = {}) {
  detail::requireSize("u", static_cast<long>(u.size()), arm.links());
  arm.checkCoordinates(start, "start");
  return detail::newtonEquilibrium(arm, typename ArmT::Vector(start), typename ArmT::JointVector(u),
                                   0, options);
}

}  // namespace flexlink
