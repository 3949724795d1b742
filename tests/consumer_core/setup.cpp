// The separately compiled setup in a project of its own (docs/cpp.md, "Compile time"): this file
// compiles detail::buildArmSetup once; main.cpp, built with FLEXLINK_SEPARATE_SETUP, only
// declares it.
#define FLEXLINK_SETUP_SOURCE
#include <flexlink/arm/arm_setup.hpp>
