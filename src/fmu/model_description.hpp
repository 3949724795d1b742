// modelDescription.xml of a flexlink FMU (FMI 2.0, Model Exchange and Co-Simulation), from the
// variables of fmu_layout.hpp.
#pragma once

#include <string>

#include "fmu_layout.hpp"

namespace flexlink::fmu {

struct Description {
  std::string modelName, modelIdentifier, guid, description, generationTool;
  double stopTime = 2.0, stepSize = 1e-3;  ///< the default experiment
};

/// The XML text; every text escaped for XML attributes.
std::string modelDescription(const Layout& layout, const Description& d);

/// `text` as an XML attribute value: & < > " ' escaped, control characters replaced by spaces.
std::string xmlAttribute(const std::string& text);

}  // namespace flexlink::fmu
