// flexlink::setup: the size-independent part of Arm's setup (flexlink/arm/arm_setup.hpp),
// compiled once. Programs that link this target get FLEXLINK_SEPARATE_SETUP defined, so their
// translation units declare detail::buildArmSetup instead of compiling it.
#define FLEXLINK_SETUP_SOURCE
#include "flexlink/arm/arm_setup.hpp"
