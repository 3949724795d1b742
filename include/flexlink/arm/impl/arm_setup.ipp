// Definition of detail::buildArmSetup (arm_setup.hpp): inline in header-only use, compiled
// once into flexlink::setup with FLEXLINK_SETUP_SOURCE.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "flexlink/arm/arm_setup.hpp"
#include "flexlink/arm/distal_chain.hpp"
#include "flexlink/arm/inertia_terms.hpp"

namespace flexlink {
namespace detail {

#if defined(FLEXLINK_SETUP_SOURCE)
ArmSetup buildArmSetup(const ArmParameters& parameters) {
#else
inline ArmSetup buildArmSetup(const ArmParameters& parameters) {
#endif
  ArmSetup s;
  const int n = static_cast<int>(parameters.links.size());
  s.links = n;
  int N = n;
  for (int i = 0; i < n; ++i) {
    const int m = parameters.links[static_cast<std::size_t>(i)].modes;
    s.offsets.push_back(N);
    s.modes.push_back(m);
    N += m;
  }
  s.coordinates = N;
  s.boundary = distalTipBodies(parameters);
  s.modeSets = linkModeSets(parameters, s.boundary);
  s.tipValue = Eigen::VectorXd::Zero(N);
  s.tipSlope = Eigen::VectorXd::Zero(N);
  s.stiffness = Eigen::VectorXd::Zero(N);
  s.linkOf.assign(static_cast<std::size_t>(N), -1);
  std::vector<LinkInertiaData> data;
  for (int i = 0; i < n; ++i) {
    const LinkParameters& L = parameters.links[static_cast<std::size_t>(i)];
    LinkInertiaData d;
    d.length = L.length;
    d.mass = L.mass();
    d.firstMoment = 0.5 * L.mass() * L.length;
    d.secondMoment = L.mass() * L.length * L.length / 3.0;
    d.tipPointMass = (i + 1 < n) ? parameters.links[static_cast<std::size_t>(i + 1)].hubMass
                                 : parameters.payload.mass;
    d.hubInertia = L.hubInertia;
    d.offset = s.offsets[static_cast<std::size_t>(i)];
    const int m = s.modes[static_cast<std::size_t>(i)];
    d.tipValue = Eigen::VectorXd::Zero(m);
    d.tipSlope = Eigen::VectorXd::Zero(m);
    d.v = Eigen::VectorXd::Zero(m);
    d.w = Eigen::VectorXd::Zero(m);
    d.z = Eigen::MatrixXd::Zero(m, m);
    if (const auto& set = s.modeSets[static_cast<std::size_t>(i)]) {
      d.tipValue = set->tipValue();
      d.tipSlope = set->tipSlope();
      d.v = set->v();
      d.w = set->w();
      d.z = set->z();
      for (int j = 0; j < m; ++j) {
        s.tipValue(d.offset + j) = d.tipValue(j);
        s.tipSlope(d.offset + j) = d.tipSlope(j);
        s.stiffness(d.offset + j) = set->omega()(j) * set->omega()(j) * L.mass();
        s.linkOf[static_cast<std::size_t>(d.offset + j)] = i;
      }
    }
    data.push_back(d);
  }
  // The constant coefficients of B (eq. 32 generalised), compiled into the table.
  s.table = InertiaTable::compile(expandInertia(data, parameters.payload.inertia, N), n, N);
  s.composite = compositeLinkTerms(data);
  s.constantInertia = expandRotationalInertia(data, parameters.payload.inertia, N);
  for (const CompositeLinkTerms& T : s.composite) {  // (their factor |W|^2 is 1 to first order)
    s.constantInertia.block(T.offset, T.offset, T.modes, T.modes) += T.z;
  }
  s.firstMoment = expandFirstMoment(data, N);
  if (parameters.model == ArmModel::Nonlinear) {
    for (int i = 0; i < n; ++i) {
      const auto& set = s.modeSets[static_cast<std::size_t>(i)];
      s.nonlinear.push_back(nonlinearLinkTerms(parameters.links[static_cast<std::size_t>(i)],
                                               s.offsets[static_cast<std::size_t>(i)],
                                               set ? &*set : nullptr));
    }
  }
  if (parameters.model == ArmModel::GeometricallyExact) {
    for (int i = 0; i < n; ++i) {
      const auto& set = s.modeSets[static_cast<std::size_t>(i)];
      s.exact.push_back(exactLinkTerms(parameters.links[static_cast<std::size_t>(i)],
                                       s.offsets[static_cast<std::size_t>(i)],
                                       set ? &*set : nullptr, parameters.quadratureRefinement));
    }
  }
  return s;
}

}  // namespace detail
}  // namespace flexlink
