// modelDescription.xml of a flexlink FMU (model_description.hpp).
#include "model_description.hpp"

#include <sstream>

namespace flexlink::fmu {

std::string xmlAttribute(const std::string& text) {
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else if (c == '\'')
      out += "&apos;";
    else if (u < 0x20 || u == 0x7f)
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string modelDescription(const Layout& l, const Description& d) {
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"" << xmlAttribute(d.modelName)
    << "\" guid=\"" << d.guid << "\" description=\"" << xmlAttribute(d.description)
    << "\" generationTool=\"" << xmlAttribute(d.generationTool)
    << "\" variableNamingConvention=\"flat\" numberOfEventIndicators=\"0\">\n";
  const char* common =
      "needsExecutionTool=\"false\" canNotUseMemoryManagementFunctions=\"true\" "
      "canGetAndSetFMUstate=\"false\" canSerializeFMUstate=\"false\" "
      "providesDirectionalDerivative=\"true\"";
  x << "  <ModelExchange modelIdentifier=\"" << d.modelIdentifier
    << "\" completedIntegratorStepNotNeeded=\"true\" " << common << "/>\n";
  x << "  <CoSimulation modelIdentifier=\"" << d.modelIdentifier
    << "\" canHandleVariableCommunicationStepSize=\"true\" canInterpolateInputs=\"false\" "
       "maxOutputDerivativeOrder=\"0\" canRunAsynchronuously=\"false\" "
    << common << "/>\n";
  x << "  <UnitDefinitions>\n"
       "    <Unit name=\"rad\"><BaseUnit rad=\"1\"/></Unit>\n"
       "    <Unit name=\"m\"><BaseUnit m=\"1\"/></Unit>\n"
       "    <Unit name=\"s\"><BaseUnit s=\"1\"/></Unit>\n"
       "    <Unit name=\"rad/s\"><BaseUnit rad=\"1\" s=\"-1\"/></Unit>\n"
       "    <Unit name=\"m/s\"><BaseUnit m=\"1\" s=\"-1\"/></Unit>\n"
       "    <Unit name=\"rad/s2\"><BaseUnit rad=\"1\" s=\"-2\"/></Unit>\n"
       "    <Unit name=\"m/s2\"><BaseUnit m=\"1\" s=\"-2\"/></Unit>\n"
       "    <Unit name=\"N.m\"><BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/></Unit>\n"
       "    <Unit name=\"J\"><BaseUnit kg=\"1\" m=\"2\" s=\"-2\"/></Unit>\n"
       "  </UnitDefinitions>\n";
  x << "  <TypeDefinitions>\n"
       "    <SimpleType name=\"flexlink.Integrator\">\n      <Enumeration>\n"
       "        <Item name=\"rk4\" value=\"1\" description=\"RK4 at rk4_step\"/>\n"
       "        <Item name=\"cvode_bdf\" value=\"2\" description=\"CVODE, BDF\"/>\n"
       "        <Item name=\"cvode_adams\" value=\"3\" description=\"CVODE, Adams\"/>\n"
       "      </Enumeration>\n    </SimpleType>\n  </TypeDefinitions>\n";
  x << "  <DefaultExperiment startTime=\"0\" stopTime=\"" << d.stopTime
    << "\" tolerance=\"1e-08\" stepSize=\"" << d.stepSize << "\"/>\n";
  x << "  <ModelVariables>\n";
  for (const Variable& v : l.variables) {
    x << "    <ScalarVariable name=\"" << xmlAttribute(v.name) << "\" valueReference=\""
      << v.reference << "\"";
    if (!v.description.empty()) x << " description=\"" << xmlAttribute(v.description) << "\"";
    std::string real = v.unit.empty() ? "<Real" : "<Real unit=\"" + v.unit + "\"";
    switch (v.role) {
      case Role::Position:
      case Role::Rate:
        x << " causality=\"local\" variability=\"continuous\" initial=\"exact\">\n";
        real += " start=\"0\"";
        break;
      case Role::DerPosition:
        x << " causality=\"local\" variability=\"continuous\" initial=\"calculated\">\n";
        real += " derivative=\"" + std::to_string(l.position(0) + v.index + 1) + "\"";
        break;
      case Role::DerRate:
        x << " causality=\"local\" variability=\"continuous\" initial=\"calculated\">\n";
        real += " derivative=\"" + std::to_string(l.rate(v.index) + 1) + "\"";
        break;
      case Role::Input:
        x << " causality=\"input\" variability=\"continuous\">\n";
        real += " start=\"0\"";
        break;
      case Role::Output:
        x << " causality=\"output\" variability=\"continuous\" initial=\"calculated\">\n";
        break;
      case Role::Parameter: {
        x << " causality=\"parameter\" variability=\"fixed\" initial=\"exact\">\n";
        static const char* const ranges[RealParameters] = {
            " start=\"0.001\" min=\"1e-09\" max=\"1\"",
            " start=\"1e-08\" min=\"1e-15\" max=\"0.1\"",
            " start=\"1e-10\" min=\"1e-20\" max=\"1\"", " start=\"0\" min=\"0\" max=\"1\""};
        real += ranges[v.index];
        break;
      }
      case Role::Integrator:
        x << " causality=\"parameter\" variability=\"fixed\" initial=\"exact\">\n";
        real = "<Enumeration declaredType=\"flexlink.Integrator\" start=\"1\"";
        break;
    }
    x << "      " << real << "/>\n    </ScalarVariable>\n";
  }
  x << "  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n";
  for (int o = 0; o < l.outputs(); ++o)
    x << "      <Unknown index=\"" << l.output(o) + 1 << "\"/>\n";
  x << "    </Outputs>\n    <Derivatives>\n";
  for (int k = 0; k < l.coordinates; ++k)
    x << "      <Unknown index=\"" << l.derPosition(k) + 1 << "\"/>\n";
  for (int k = 0; k < l.coordinates; ++k)
    x << "      <Unknown index=\"" << l.derRate(k) + 1 << "\"/>\n";
  x << "    </Derivatives>\n    <InitialUnknowns>\n";
  for (int k = 0; k < l.coordinates; ++k)
    x << "      <Unknown index=\"" << l.derPosition(k) + 1 << "\"/>\n";
  for (int k = 0; k < l.coordinates; ++k)
    x << "      <Unknown index=\"" << l.derRate(k) + 1 << "\"/>\n";
  for (int o = 0; o < l.outputs(); ++o)
    x << "      <Unknown index=\"" << l.output(o) + 1 << "\"/>\n";
  x << "    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n";
  return x.str();
}

}  // namespace flexlink::fmu
