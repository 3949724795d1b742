/// \file
/// Umbrella header of the header-only core of flexlink (everything but the CVODE wrapper,
/// which is in flexlink/simulate/cvode.hpp and links SUNDIALS).
#pragma once

#include "flexlink/arm/arm_model.hpp"
#include "flexlink/arm/arm_setup.hpp"
#include "flexlink/arm/composite_terms.hpp"
#include "flexlink/arm/conditioning.hpp"
#include "flexlink/arm/derivatives.hpp"
#include "flexlink/arm/distal_chain.hpp"
#include "flexlink/arm/dynamics.hpp"
#include "flexlink/arm/gravity.hpp"
#include "flexlink/arm/inertia_terms.hpp"
#include "flexlink/arm/joint_space_dynamics.hpp"
#include "flexlink/arm/kinematics.hpp"
#include "flexlink/arm/linearization.hpp"
#include "flexlink/arm/parameters.hpp"
#include "flexlink/arm/regressor.hpp"
#include "flexlink/arm/statics.hpp"
#include "flexlink/arm/two_link_explicit.hpp"
#include "flexlink/arm/validity.hpp"
#include "flexlink/beam/boundary.hpp"
#include "flexlink/beam/frequency_equation.hpp"
#include "flexlink/beam/mode_set.hpp"
#include "flexlink/beam/mode_shape.hpp"
#include "flexlink/core/cholesky.hpp"
#include "flexlink/core/exception.hpp"
#include "flexlink/version.hpp"
