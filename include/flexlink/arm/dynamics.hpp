/// \file
/// Equations of motion B(q) qdd + h(q, qd) + K q + D qd + g(q) = Q u (eq. 25, plus gravity.hpp's
/// g(q) for a vertical-plane arm) over an Arm.
///
/// First-order model: B is evaluated from the coefficient table of inertia_terms.hpp (or the
/// generated kernel); h from the Christoffel symbols of that B (eq. 26) written as
/// h = Bdot qd - 1/2 d(qd^T B qd)/dq, term by term, so its cost is linear in the number of
/// coefficients. Nonlinear model: both by the recursion of nonlinear_dynamics.hpp. All functions
/// here are noexcept and allocate nothing for fixed sizes; sizes are asserted (eigen_assert) for
/// dynamic ones.
///
/// This header gathers the algorithms of the equations of motion, one topic per header.
#pragma once

#include "flexlink/arm/arm_data.hpp"
#include "flexlink/arm/coriolis.hpp"
#include "flexlink/arm/elastic_forces.hpp"
#include "flexlink/arm/energy.hpp"
#include "flexlink/arm/forward_dynamics.hpp"
#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/inertia.hpp"
#include "flexlink/arm/inverse_dynamics.hpp"
