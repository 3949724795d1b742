/// \file
/// Library version.
#pragma once

#define FLEXLINK_VERSION_MAJOR 0
#define FLEXLINK_VERSION_MINOR 1
#define FLEXLINK_VERSION_PATCH 0

namespace flexlink {
inline constexpr const char* kVersion = "0.1.0";
}
