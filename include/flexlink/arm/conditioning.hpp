/// \file
/// Numerical conditioning of an arm at setup: are its mode shapes still orthogonal in the
/// boundary-weighted product (eq. 30) and is B positive definite at the reference pose with a
/// margin above rounding? Parameters that pass validation one by one can still fail here
/// (e.g. a payload inertia 1e9 times rho l^3), and forward dynamics would return NaN.
#pragma once

#include <Eigen/Eigenvalues>
#include <sstream>
#include <string>

#include "flexlink/arm/dynamics.hpp"
#include "flexlink/core/exception.hpp"

namespace flexlink {

/// What conditioning() measured.
struct ConditioningReport {
  /// Limits: orthogonality error max |G_jk / m - delta_jk| (G of ModeSet::orthogonality(),
  /// 4e-11 at 20 modes for well-posed links) and lambda_min / lambda_max of B at the
  /// reference pose (below 1e-12 a solve keeps fewer than 4 significant digits).
  static constexpr double maxOrthogonalityError = 1e-6;
  static constexpr double minEigenvalueRatio = 1e-12;

  double orthogonalityError = 0.0;
  int worstLink = -1;  ///< link of the largest orthogonality error (-1: no flexible link)
  double minEigenvalue = 0.0, maxEigenvalue = 0.0;  ///< of B(q_ref), q_ref = (theta_ref, 0)

  double eigenvalueRatio() const noexcept {
    return maxEigenvalue > 0.0 ? minEigenvalue / maxEigenvalue : 0.0;
  }
  bool wellConditioned() const noexcept {
    return orthogonalityError <= maxOrthogonalityError && eigenvalueRatio() >= minEigenvalueRatio;
  }
  /// Why the arm is not well conditioned (empty if it is).
  std::string reason() const {
    const auto brief = [](double value) {
      std::ostringstream out;
      out.precision(3);
      out << value;
      return out.str();
    };
    if (!(orthogonalityError <= maxOrthogonalityError)) {
      return "links[" + std::to_string(worstLink) + "]: the mode shapes are numerically not " +
             "orthogonal (error " + brief(orthogonalityError) + " > " +
             brief(maxOrthogonalityError) +
             "): fewer modes, or a tip body closer in size to the link";
    }
    if (!(eigenvalueRatio() >= minEigenvalueRatio)) {
      return "B at the reference pose is numerically singular (eigenvalues " +
             brief(minEigenvalue) + " to " + brief(maxEigenvalue) + ", ratio below " +
             brief(minEigenvalueRatio) +
             "): masses and inertias differ by too many orders of magnitude";
    }
    return {};
  }
};

/// Measures the orthogonality of every link's modes and the eigenvalues of B at the
/// reference pose (joints at boundary reference angles, deflections 0). Setup path.
template <class ArmT>
ConditioningReport conditioning(const ArmT& arm) {
  ConditioningReport report;
  for (int i = 0; i < arm.links(); ++i) {
    if (!arm.isFlexible(i)) continue;
    const DynamicModeSet& set = arm.modeSet(i);
    const Eigen::MatrixXd g = set.orthogonality() / set.linkMass();
    const double error = (g - Eigen::MatrixXd::Identity(g.rows(), g.cols())).cwiseAbs().maxCoeff();
    if (!(error <= report.orthogonalityError)) {
      report.orthogonalityError = error;
      report.worstLink = i;
    }
  }
  typename ArmT::Vector q = ArmT::Vector::Zero(arm.coordinates());
  const auto& reference = arm.parameters().boundary.referenceAngles;
  for (int i = 0; i < arm.links() && !reference.empty(); ++i)
    q(i) = reference[static_cast<std::size_t>(i)];
  const Eigen::MatrixXd B = inertia(arm, q);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(B, Eigen::EigenvaluesOnly);
  if (eigen.info() == Eigen::Success && B.allFinite()) {
    report.minEigenvalue = eigen.eigenvalues().minCoeff();
    report.maxEigenvalue = eigen.eigenvalues().maxCoeff();
  }
  return report;
}

/// Throws InvalidParameter with ConditioningReport::reason() unless the arm is well
/// conditioned.
template <class ArmT>
void requireWellConditioned(const ArmT& arm) {
  const ConditioningReport report = conditioning(arm);
  if (!report.wellConditioned()) throw InvalidParameter(report.reason());
}

}  // namespace flexlink
