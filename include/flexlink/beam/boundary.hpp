/// \file
/// Beam properties and the tip body of a clamped-mass link (paper Sec. IV, eq. 16).
#pragma once

#include <string>

#include "flexlink/core/exception.hpp"

namespace flexlink {

/// Uniform Euler-Bernoulli beam: length l [m], linear density rho [kg/m], flexural rigidity
/// EI [N m^2] (paper eq. 14).
struct BeamProperties {
  double length = 0.0;
  double density = 0.0;
  double rigidity = 0.0;

  double mass() const noexcept { return density * length; }

  /// Throws InvalidParameter naming `prefix.length` etc. when a value is not positive.
  void validate(const std::string& prefix = "beam") const {
    detail::requirePositive(prefix + ".length", length);
    detail::requirePositive(prefix + ".density", density);
    detail::requirePositive(prefix + ".rigidity", rigidity);
  }
};

/// Rigid body at the free end of a link, seen from the tip (paper eq. 16): mass M_L [kg],
/// first moment (MD) [kg m] along the link axis, inertia J_L [kg m^2] about the tip.
/// Its mass matrix [[M_L, MD], [MD, J_L]] for (tip deflection, tip slope) must be positive
/// semidefinite.
struct TipBody {
  double mass = 0.0;
  double inertia = 0.0;
  double firstMoment = 0.0;

  void validate(const std::string& prefix = "tip") const {
    detail::requireNonNegative(prefix + ".mass", mass);
    detail::requireNonNegative(prefix + ".inertia", inertia);
    detail::requireFinite(prefix + ".first_moment", firstMoment);
    if (firstMoment * firstMoment > mass * inertia * (1.0 + 1e-12)) {
      throw InvalidParameter(
          prefix + ".first_moment = " + detail::formatValue(firstMoment) +
          " exceeds sqrt(mass * inertia) = " + detail::formatValue(std::sqrt(mass * inertia)) +
          ": the tip body's mass matrix is not positive semidefinite");
    }
  }
};

/// Tip body in units of the beam: mu = M_L/(rho l), j = J_L/(rho l^3), d = MD/(rho l^2).
struct DimensionlessTip {
  double mu = 0.0;
  double j = 0.0;
  double d = 0.0;

  static DimensionlessTip from(const BeamProperties& beam, const TipBody& tip) noexcept {
    const double m = beam.mass();
    const double l = beam.length;
    return {tip.mass / m, tip.inertia / (m * l * l), tip.firstMoment / (m * l)};
  }
};

}  // namespace flexlink
