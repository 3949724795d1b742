/// \file
/// The distal chain of each link: the tip body (M_L, J_L, MD) that the links beyond it and the
/// payload present at its tip (eq. 16, 28, 29), and the clamped-mass mode sets it bounds.
#pragma once

#include <complex>
#include <optional>
#include <string>
#include <vector>

#include "flexlink/arm/parameters.hpp"
#include "flexlink/beam/mode_set.hpp"
#include "flexlink/core/exception.hpp"
#include "flexlink/core/setup_linkage.hpp"

namespace flexlink {

/// Tip body of every link: the undeformed distal chain (hub masses and inertias, links as
/// uniform rods at the reference angles of BoundaryConditions) and the payload, seen from the
/// tip frame of the link (x along it). The first moment MD is kept only for
/// BoundaryConditions::FirstMoment::ExactAtReference.
FLEXLINK_SETUP_INLINE std::vector<TipBody> distalTipBodies(const ArmParameters& parameters)
#if FLEXLINK_SETUP_DEFINITIONS
{
  const auto& links = parameters.links;
  const int n = static_cast<int>(links.size());
  std::vector<double> ref = parameters.boundary.referenceAngles;
  if (ref.empty()) ref.assign(static_cast<std::size_t>(n), 0.0);
  const Payload& payload = parameters.payload;
  std::vector<TipBody> tips;
  tips.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    TipBody tip;
    double firstMoment = 0.0;
    std::complex<double> joint(0.0, 0.0);
    double heading = 0.0;
    for (int k = i + 1; k < n; ++k) {
      const LinkParameters& L = links[static_cast<std::size_t>(k)];
      heading += ref[static_cast<std::size_t>(k)];
      const std::complex<double> dir = std::polar(1.0, heading);
      const double m = L.mass();
      tip.mass += L.hubMass + m;
      tip.inertia += L.hubInertia + L.hubMass * std::norm(joint);
      tip.inertia += m * L.length * L.length / 3.0 + m * std::norm(joint) +
                     m * L.length * std::real(std::conj(joint) * dir);
      firstMoment += L.hubMass * joint.real() + m * (joint.real() + 0.5 * L.length * dir.real());
      joint += L.length * dir;
    }
    tip.mass += payload.mass;
    tip.inertia += payload.inertia + payload.mass * std::norm(joint);
    firstMoment += payload.mass * joint.real();
    tip.firstMoment =
        parameters.boundary.firstMoment == BoundaryConditions::FirstMoment::ExactAtReference
            ? firstMoment
            : 0.0;
    tips.push_back(tip);
  }
  return tips;
}
#else
    ;
#endif

/// Mode set of every link, clamped at its hub and bounded by its tip body; empty for a rigid
/// link (0 modes). Throws InvalidParameter naming the link and its tip body if the modes cannot
/// be computed.
FLEXLINK_SETUP_INLINE std::vector<std::optional<DynamicModeSet>> linkModeSets(
    const ArmParameters& parameters, const std::vector<TipBody>& tips)
#if FLEXLINK_SETUP_DEFINITIONS
{
  std::vector<std::optional<DynamicModeSet>> sets;
  sets.reserve(parameters.links.size());
  for (std::size_t i = 0; i < parameters.links.size(); ++i) {
    const LinkParameters& L = parameters.links[i];
    if (L.modes == 0) {
      sets.emplace_back(std::nullopt);
      continue;
    }
    const TipBody& tip = tips[i];
    try {
      sets.emplace_back(
          DynamicModeSet(BeamProperties{L.length, L.density, L.rigidity}, tip, L.modes));
    } catch (const Error& e) {  // name the link and the tip body it was bounded by
      throw InvalidParameter(
          "links[" + std::to_string(i) + "]: the modes of the link (tip body M_L = " +
          detail::formatValue(tip.mass) + " kg, J_L = " + detail::formatValue(tip.inertia) +
          " kg m^2 from the distal chain) cannot be computed: " + e.what());
    }
  }
  return sets;
}
#else
    ;
#endif

}  // namespace flexlink
