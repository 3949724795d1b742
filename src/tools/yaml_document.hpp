// One YAML document from text, as every file the tools read must be (src/tools/arm_file.cpp).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace flexlink::tools {

/// The single YAML document of `text`; InputError "PATH:LINE:COL: ..." for text that is not
/// UTF-8, malformed YAML or a second document (`kind` names the file in that message, e.g.
/// "an arm file"). An empty text gives a null node.
YAML::Node loadSingleDocument(const std::string& text, const std::string& path,
                              const std::string& kind);

}  // namespace flexlink::tools
