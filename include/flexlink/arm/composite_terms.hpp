/// \file
/// Setup-time constants of the composite-body evaluation of the first-order model
/// (composite_dynamics.hpp): each link's body moments with its tip point mass (the next hub or
/// the payload) in the link frame, and the constant rotational part of B (hub and payload
/// inertias, eqs. 9 and 11).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "flexlink/arm/inertia_terms.hpp"
#include "flexlink/core/setup_linkage.hpp"

namespace flexlink {

/// Moments of link i's body (the beam and its tip point mass) over x and the mode shapes,
/// rho(x) = x + i y(x), y = phi^T delta (the sums of eq. 24 with the tip mass added).
struct CompositeLinkTerms {
  int offset = 0;                      ///< index of delta_i1 in q
  int modes = 0;                       ///< m_i
  double length = 0;                   ///< l_i
  double mass = 0;                     ///< M0 = integral dm
  double first = 0;                    ///< M1 = integral x dm
  double second = 0;                   ///< M2 = integral x^2 dm
  Eigen::VectorXd v;                   ///< integral phi_j dm
  Eigen::VectorXd w;                   ///< integral x phi_j dm
  Eigen::MatrixXd z;                   ///< integral phi_j phi_k dm
  Eigen::VectorXd tipValue, tipSlope;  ///< phi_j(l_i), phi_j'(l_i)
};

/// The body moments of every link, from the per-link data of the expansion.
FLEXLINK_SETUP_INLINE std::vector<CompositeLinkTerms> compositeLinkTerms(
    const std::vector<LinkInertiaData>& links)
#if FLEXLINK_SETUP_DEFINITIONS
{
  std::vector<CompositeLinkTerms> out;
  for (const LinkInertiaData& L : links) {
    const double tip = L.tipPointMass;
    CompositeLinkTerms t;
    t.offset = L.offset;
    t.modes = static_cast<int>(L.tipValue.size());
    t.length = L.length;
    t.mass = L.mass + tip;
    t.first = L.firstMoment + tip * L.length;
    t.second = L.secondMoment + tip * L.length * L.length;
    t.v = L.v + tip * L.tipValue;
    t.w = L.w + tip * L.length * L.tipValue;
    t.z = L.z + tip * L.tipValue * L.tipValue.transpose();
    t.tipValue = L.tipValue;
    t.tipSlope = L.tipSlope;
    out.push_back(t);
  }
  return out;
}
#else
    ;
#endif

/// The constant part of B from the rotational inertias: hub i turns at theta_1' + .. + theta_i'
/// + the tip slope rates of links 1..i-1, the payload at theta_1' + .. + theta_n' + all of them.
FLEXLINK_SETUP_INLINE Eigen::MatrixXd expandRotationalInertia(
    const std::vector<LinkInertiaData>& links, double payloadInertia, int coordinates)
#if FLEXLINK_SETUP_DEFINITIONS
{
  const int n = static_cast<int>(links.size());
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(coordinates, coordinates);
  const auto add = [&](double inertia, int lastTheta, int lastSlopeLink) {
    Eigen::VectorXd a = Eigen::VectorXd::Zero(coordinates);
    for (int k = 0; k < lastTheta; ++k) a(k) = 1.0;
    for (int k = 0; k < lastSlopeLink; ++k) {
      const LinkInertiaData& L = links[static_cast<std::size_t>(k)];
      a.segment(L.offset, L.tipSlope.size()) = L.tipSlope;
    }
    B.noalias() += inertia * a * a.transpose();
  };
  for (int i = 1; i <= n; ++i) add(links[static_cast<std::size_t>(i - 1)].hubInertia, i, i - 1);
  add(payloadInertia, n, n);
  return B;
}
#else
    ;
#endif

}  // namespace flexlink
