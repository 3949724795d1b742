/// \file
/// The part of an Arm's setup that does not depend on its compile-time sizes: the tip bodies
/// and mode sets of the distal chain, K, the coefficient tables and the nonlinear model's
/// modal tensors, in run-time-sized containers that Arm<Links, Modes...> copies into its own.
///
/// Header-only by default (`buildArmSetup` is inline). With FLEXLINK_SEPARATE_SETUP defined
/// (the CMake target flexlink::setup defines it for its users) the function is only declared
/// here and compiled once, in the flexlink::setup library (src/setup/arm_setup.cpp), as in
/// Boost.Asio's separate compilation: a translation unit that builds an Arm then compiles
/// none of the root finding, quadrature and expansion (docs/architecture.md, "Compile time").
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "flexlink/arm/composite_terms.hpp"
#include "flexlink/arm/exact_terms.hpp"
#include "flexlink/arm/inertia_table.hpp"
#include "flexlink/arm/nonlinear_terms.hpp"
#include "flexlink/arm/parameters.hpp"
#include "flexlink/beam/mode_set.hpp"

namespace flexlink {

/// What Arm's constructor computes for any sizes (arm_model.hpp has the accessors).
struct ArmSetup {
  int links = 0;
  int coordinates = 0;
  std::vector<int> offsets, modes;  ///< index of delta_i1 in q and m_i, per link
  std::vector<int> linkOf;          ///< link of each coordinate (-1 for a joint angle)
  std::vector<TipBody> boundary;    ///< tip body of each link (distal_chain.hpp)
  std::vector<std::optional<DynamicModeSet>> modeSets;  ///< empty for a rigid link
  Eigen::VectorXd tipValue, tipSlope, stiffness;        ///< per coordinate
  InertiaTable table;                                   ///< coefficients of B, compiled
  std::vector<CompositeLinkTerms> composite;            ///< body moments per link
  Eigen::MatrixXd constantInertia;  ///< constant part of B: rotational inertias, modal masses
  Eigen::MatrixXcd firstMoment;     ///< rows Theta_k, columns (1, delta)
  std::vector<NonlinearLinkTerms> nonlinear;  ///< nonlinear model's tensors (else empty)
  std::vector<ExactLinkTerms> exact;  ///< geometrically exact model's quadrature (else empty)
};

namespace detail {
/// The setup of an arm with valid `parameters` (ArmParameters::validate() has passed). Throws
/// InvalidParameter if a link's modes cannot be computed.
ArmSetup buildArmSetup(const ArmParameters& parameters);
}  // namespace detail

}  // namespace flexlink

#if !defined(FLEXLINK_SEPARATE_SETUP) || defined(FLEXLINK_SETUP_SOURCE)
#include "flexlink/arm/impl/arm_setup.ipp"
#endif
