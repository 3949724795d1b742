// One YAML document from text, as every file the tools read must be (src/tools/arm_file.cpp).
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <string>

namespace flexlink::tools {

/// The single YAML document of `text`; InputError "PATH:LINE:COL: ..." for text that is not
/// UTF-8, malformed YAML, more than `maxNodes` nodes with its aliases expanded, or a second
/// document (`kind` names the text in that message, e.g. "an arm file"). An empty text gives a
/// null node. `aliases`, if given, receives the number of aliases.
YAML::Node loadSingleDocument(const std::string& text, const std::string& path,
                              const std::string& kind, std::size_t* aliases = nullptr,
                              std::size_t maxNodes = FileLimits::maxExpandedNodes);

}  // namespace flexlink::tools
