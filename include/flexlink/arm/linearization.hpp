/// \file
/// Linearisation of eq. (25) about an equilibrium and the arm-level natural modes at a
/// configuration (the paper's Sec. VI discussion of theta_2 = 0 versus +-pi/2).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <string>

#include "flexlink/arm/dynamics.hpp"
#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/statics.hpp"

namespace flexlink {

/// State-space matrices of x = (q, qd) about an equilibrium (q0, qd = 0, u0), i.e.
/// K q0 + g(q0) = Q u0 (for the horizontal arm: any joint angles, zero deflections, u0 = 0).
/// There h and its derivatives vanish (h is quadratic in qd), so exactly
///   A = [[0, I], [-B(q0)^-1 (K + dg/dq), -B(q0)^-1 D]],   B_u = [[0], [B(q0)^-1 Q]].
template <class ArmT>
struct Linearization {
  using StateMatrix = Eigen::Matrix<
      double,
      ArmT::Traits::coordinates == Eigen::Dynamic ? Eigen::Dynamic : 2 * ArmT::Traits::coordinates,
      ArmT::Traits::coordinates == Eigen::Dynamic ? Eigen::Dynamic : 2 * ArmT::Traits::coordinates>;
  using InputMatrix =
      Eigen::Matrix<double,
                    ArmT::Traits::coordinates == Eigen::Dynamic ? Eigen::Dynamic
                                                                : 2 * ArmT::Traits::coordinates,
                    ArmT::Traits::links>;
  StateMatrix A;
  InputMatrix Bu;
};

/// Linearises about (q0, 0, u0); throws InvalidParameter if (q0, u0) is not an equilibrium
/// (holdingEquilibrium / staticEquilibrium in statics.hpp find one under gravity).
template <class ArmT, class DerivedQ, class DerivedU>
Linearization<ArmT> linearize(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0,
                              const Eigen::MatrixBase<DerivedU>& u0) {
  arm.checkCoordinates(q0, "q0");
  detail::requireSize("u0", static_cast<long>(u0.size()), arm.links());
  const int n = arm.links(), N = arm.coordinates();
  const typename ArmT::Vector q(q0);
  double scale = 0.0;
  const typename ArmT::Vector residual =
      detail::staticResidual(arm, q, typename ArmT::JointVector(u0), &scale);
  Eigen::Index worst = 0;
  if (residual.cwiseAbs().maxCoeff(&worst) > 1e-8 * scale) {
    const int k = static_cast<int>(worst);
    throw InvalidParameter("q0[" + std::to_string(k) + "] = " + detail::formatValue(q(k)) +
                           " is not an equilibrium with u0: (K q0 + g(q0) - Q u0)[" +
                           std::to_string(k) + "] = " + detail::formatValue(residual(k)) +
                           " (the horizontal arm rests with zero deflections)");
  }
  const typename ArmT::Matrix B = inertia(arm, q);
  const Eigen::LLT<typename ArmT::Matrix> llt(B);
  const typename ArmT::Matrix stiffness = staticStiffness(arm, q);
  Linearization<ArmT> lin;
  lin.A.setZero(2 * N, 2 * N);
  lin.A.topRightCorner(N, N).setIdentity();
  lin.A.bottomLeftCorner(N, N) = -llt.solve(stiffness);
  lin.A.bottomRightCorner(N, N) = -llt.solve(arm.damping());
  lin.Bu.setZero(2 * N, n);
  lin.Bu.bottomRows(N) = llt.solve(arm.inputMatrix());
  return lin;
}

/// Linearises the horizontal arm about (q0, 0, u0 = 0).
template <class ArmT, class DerivedQ>
Linearization<ArmT> linearize(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0) {
  return linearize(arm, q0, ArmT::JointVector::Zero(arm.links()));
}

/// Natural modes of the undamped arm linearised at an equilibrium q0: generalised eigenpairs
/// (K + dg/dq(q0)) v = w^2 B(q0) v. `jointsClamped`: only the deflection coordinates move
/// (theta fixed); otherwise the joints are free (torques held at u0) and, without gravity, the
/// first n frequencies are the zero rigid-body ones.
struct ArmModes {
  Eigen::VectorXd frequencyHz;  ///< ascending; negative: an unstable mode, -sqrt(-w^2) / 2 pi
  Eigen::MatrixXd shapes;       ///< columns: B-normalised mode vectors
};

namespace detail {
/// The modes of K v = w^2 B v (B positive definite), as ArmModes.
inline ArmModes generalizedModes(const Eigen::MatrixXd& K, const Eigen::MatrixXd& B) {
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(K, B);
  if (solver.info() != Eigen::Success)
    throw NumericalFailure("armModes: the generalised eigenproblem failed");
  ArmModes modes;
  const Eigen::VectorXd lambda = solver.eigenvalues();
  const double noise = 1e-10 * std::max(1e-300, lambda.cwiseAbs().maxCoeff());
  modes.frequencyHz.resize(lambda.size());
  for (Eigen::Index k = 0; k < lambda.size(); ++k) {
    const double l = std::abs(lambda(k)) <= noise ? 0.0 : lambda(k);
    modes.frequencyHz(k) = std::copysign(std::sqrt(std::abs(l)), l) / (2.0 * M_PI);
  }
  modes.shapes = solver.eigenvectors();
  return modes;
}
}  // namespace detail

template <class ArmT, class DerivedQ>
ArmModes armModes(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0, bool jointsClamped) {
  arm.checkCoordinates(q0, "q0");
  const int n = arm.links(), N = arm.coordinates();
  const Eigen::MatrixXd B = inertia(arm, q0);
  const Eigen::MatrixXd K = staticStiffness(arm, q0);
  const int first = jointsClamped ? n : 0, size = jointsClamped ? N - n : N;
  return detail::generalizedModes(K.block(first, first, size, size),
                                  B.block(first, first, size, size));
}

}  // namespace flexlink
