// Writes the FMU of an arm file (`flexlink fmu`, flexlink.export_fmu): modelDescription.xml,
// the binary and resources/ zipped by libzip.
#pragma once

#include <string>
#include <vector>

#include "flexlink/io/arm_file.hpp"

namespace flexlink::fmu {

struct Written {
  std::string modelIdentifier, guid;
  int states = 0, inputs = 0;
};

/// The binary every FMU carries: $FLEXLINK_FMU_BINARY, else the installed one, else the build
/// tree's; throws flexlink::Error naming the places looked at.
std::string fmuBinary();

/// The model identifier for an FMU file: its stem as a C identifier.
std::string identifierOf(const std::string& fmuPath);

/// Writes the FMU of `file` (read with `overrides`, which travel in resources/overrides.txt) to
/// `zipPath` (created or truncated), with `binary` as binaries/linux64/ID.so. Throws
/// tools::InputError for an arm file the FMU cannot carry (tables outside its folder) and
/// flexlink::Error for a failure to write.
Written writeFmu(const tools::ArmFile& file, const std::vector<tools::Override>& overrides,
                 const std::string& modelIdentifier, const std::string& binary,
                 const std::string& zipPath);

}  // namespace flexlink::fmu
