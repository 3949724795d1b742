/// \file
/// How the setup functions are compiled (arm/arm_setup.hpp). Header-only (the default): inline
/// definitions in every translation unit. With FLEXLINK_SEPARATE_SETUP: declarations only, the
/// definitions compiled once where FLEXLINK_SETUP_SOURCE is defined (the flexlink::setup
/// library, src/setup/arm_setup.cpp, or one source file of the user's own).
#pragma once

#if defined(FLEXLINK_SETUP_SOURCE)
#define FLEXLINK_SETUP_DEFINITIONS 1
#define FLEXLINK_SETUP_INLINE
#elif defined(FLEXLINK_SEPARATE_SETUP)
#define FLEXLINK_SETUP_DEFINITIONS 0
#define FLEXLINK_SETUP_INLINE
#else
#define FLEXLINK_SETUP_DEFINITIONS 1
#define FLEXLINK_SETUP_INLINE inline
#endif
