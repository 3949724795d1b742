/// \file
/// Linearisation of eq. (25) about an equilibrium and the arm-level natural modes at a
/// configuration (the paper's Sec. VI discussion of theta_2 = 0 versus +-pi/2).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "flexlink/arm/dynamics.hpp"

namespace flexlink {

/// State-space matrices of x = (q, qd) about an equilibrium (q0, qd = 0, u0) of the horizontal
/// arm: any joint angles with zero deflections and zero input. There h and its q-derivative
/// vanish (h is quadratic in qd) and Q u0 - K q0 = 0, so exactly
///   A = [[0, I], [-B(q0)^-1 K, -B(q0)^-1 D]],   B_u = [[0], [B(q0)^-1 Q]].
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

/// Linearises about (q0, 0, 0); throws InvalidParameter if q0 has deflections (not an
/// equilibrium of the horizontal arm).
template <class ArmT, class DerivedQ>
Linearization<ArmT> linearize(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0) {
  arm.checkCoordinates(q0, "q0");
  const int n = arm.links(), N = arm.coordinates();
  for (int k = n; k < N; ++k) {
    if (q0(k) != 0.0) {
      throw InvalidParameter("q0[" + std::to_string(k) + "] = " + detail::formatValue(q0(k)) +
                             ": an equilibrium of the horizontal arm has zero deflections");
    }
  }
  const typename ArmT::Matrix B = inertia(arm, q0);
  const Eigen::LLT<typename ArmT::Matrix> llt(B);
  Linearization<ArmT> lin;
  lin.A.setZero(2 * N, 2 * N);
  lin.A.topRightCorner(N, N).setIdentity();
  lin.A.bottomLeftCorner(N, N) = -llt.solve(typename ArmT::Matrix(arm.stiffness().asDiagonal()));
  lin.A.bottomRightCorner(N, N) = -llt.solve(arm.damping());
  lin.Bu.setZero(2 * N, n);
  lin.Bu.bottomRows(N) = llt.solve(arm.inputMatrix());
  return lin;
}

/// Natural modes of the undamped arm linearised at q0: generalised eigenpairs K v = w^2 B(q0) v.
/// `jointsClamped`: only the deflection coordinates move (theta fixed); otherwise the joints are
/// free and the first n frequencies are the zero rigid-body ones.
struct ArmModes {
  Eigen::VectorXd frequencyHz;  ///< ascending
  Eigen::MatrixXd shapes;       ///< columns: B-normalised mode vectors
};

template <class ArmT, class DerivedQ>
ArmModes armModes(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q0, bool jointsClamped) {
  arm.checkCoordinates(q0, "q0");
  const int n = arm.links(), N = arm.coordinates();
  const Eigen::MatrixXd B = inertia(arm, q0);
  const Eigen::MatrixXd K = arm.stiffness().asDiagonal();
  const int first = jointsClamped ? n : 0, size = jointsClamped ? N - n : N;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver(
      K.block(first, first, size, size), B.block(first, first, size, size));
  if (solver.info() != Eigen::Success)
    throw NumericalFailure("armModes: the generalised eigenproblem failed");
  ArmModes modes;
  modes.frequencyHz = solver.eigenvalues().cwiseMax(0.0).cwiseSqrt() / (2.0 * M_PI);
  modes.shapes = solver.eigenvectors();
  return modes;
}

}  // namespace flexlink
