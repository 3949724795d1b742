/// \file
/// Library version. This header is its only source: CMakeLists.txt and pyproject.toml read it,
/// and CMake refuses to configure when the string and the numbers disagree.
#pragma once

#define FLEXLINK_VERSION_MAJOR 0
#define FLEXLINK_VERSION_MINOR 1
#define FLEXLINK_VERSION_PATCH 0
#define FLEXLINK_VERSION_STRING "0.1.0"

namespace flexlink {
inline constexpr const char* kVersion = FLEXLINK_VERSION_STRING;
}
