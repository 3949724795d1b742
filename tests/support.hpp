// Shared helpers of the test suite: random arms and states, finite differences.
#pragma once

#include <Eigen/Core>
#include <random>

#include "flexlink/flexlink.hpp"

namespace flexlink::test {

/// A physically plausible random arm with n links and the given modes per link.
inline ArmParameters randomArm(std::mt19937& rng, const std::vector<int>& modes) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ArmParameters arm;
  for (int m : modes) {
    LinkParameters link;
    link.length = 0.3 + 0.7 * unit(rng);
    link.density = 0.1 + 0.5 * unit(rng);
    link.rigidity = 0.5 + 5.0 * unit(rng);
    link.hubMass = 0.2 + 1.5 * unit(rng);
    link.hubInertia = 0.01 + 0.2 * unit(rng);
    link.modes = m;
    arm.links.push_back(link);
  }
  arm.payload = {0.05 + 0.2 * unit(rng), 1e-4 + 1e-3 * unit(rng)};
  return arm;
}

/// The paper's arm in a vertical plane (y up), stiffened (EI = 50 N m^2 instead of 1) so that,
/// held horizontal, link 1's tip sags 1.2 cm under the arm's weight (0.60 m with EI = 1).
inline ArmParameters verticalPaperArm(int modes = 2) {
  ArmParameters arm = deLucaSiciliano1991Arm(modes);
  for (auto& link : arm.links) link.rigidity = 50.0;
  arm.gravity = {0.0, -9.81};
  return arm;
}

/// Random state: angles in [-pi, pi], deflections of realistic size (|delta| <= scale).
template <class Vector>
Vector randomCoordinates(std::mt19937& rng, int links, int size, double deflectionScale) {
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), unit(-1.0, 1.0);
  Vector q(size);
  for (int k = 0; k < size; ++k) q(k) = k < links ? angle(rng) : deflectionScale * unit(rng);
  return q;
}

/// Largest |a - b| / max(1, |b|) entry-wise, a scale-aware relative error.
template <class A, class B>
double relativeError(const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b) {
  const double scale = std::max(1e-300, b.cwiseAbs().maxCoeff());
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

}  // namespace flexlink::test
