/// \file
/// A validity check a controller can call every cycle: is B(q) positive definite with a margin,
/// how large are the deflections against the link lengths, and is the model in use meant for
/// them (docs/models.md). noexcept; allocation-free for fixed sizes.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "flexlink/arm/dynamics.hpp"
#include "flexlink/arm/kinematics.hpp"

namespace flexlink {

/// What modelValidity measured at one state.
struct ModelValidity {
  double minEigenvalue = 0.0, maxEigenvalue = 0.0;  ///< of B(q)
  /// max_i |y_i(l_i)| / l_i, the largest tip deflection relative to its link's length
  double maxRelativeDeflection = 0.0;
  int worstLink = -1;  ///< the link of maxRelativeDeflection (-1: no flexible link)

  /// lambda_min / lambda_max of B (0 if B is not positive definite).
  double eigenvalueRatio() const noexcept {
    return minEigenvalue > 0.0 && maxEigenvalue > 0.0 ? minEigenvalue / maxEigenvalue : 0.0;
  }
  bool positiveDefinite() const noexcept { return minEigenvalue > 0.0; }
};

/// Eigenvalues of B(q) and the relative tip deflections at q.
template <class ArmT, class DerivedQ>
ModelValidity modelValidity(const ArmT& arm, const Eigen::MatrixBase<DerivedQ>& q) noexcept(
    ArmT::Traits::fixedSize) {
  eigen_assert(q.size() == arm.coordinates());
  ModelValidity v;
  typename ArmT::Matrix B(arm.coordinates(), arm.coordinates());
  inertia(arm, q, B);
  if (B.allFinite()) {
    const Eigen::SelfAdjointEigenSolver<typename ArmT::Matrix> eig(B, Eigen::EigenvaluesOnly);
    if (eig.info() == Eigen::Success) {
      v.minEigenvalue = eig.eigenvalues()(0);
      v.maxEigenvalue = eig.eigenvalues()(arm.coordinates() - 1);
    }
  } else {
    v.minEigenvalue = v.maxEigenvalue = std::numeric_limits<double>::quiet_NaN();
  }
  const typename ArmT::JointVector tip = tipDeflections(arm, q);
  for (int i = 0; i < arm.links(); ++i) {
    if (arm.modes(i) == 0) continue;
    const double r = std::abs(tip(i)) / arm.link(i).length;
    if (v.worstLink < 0 || r > v.maxRelativeDeflection) {
      v.maxRelativeDeflection = r;
      v.worstLink = i;
    }
  }
  return v;
}

}  // namespace flexlink
