// flexlink fmu (commands.hpp): an arm file as an FMI 2.0 FMU for Model Exchange and
// Co-Simulation (src/fmu: the binary it carries and fmu_writer.hpp).
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "commands.hpp"

#if FLEXLINK_WITH_FMU
#include "fmu_writer.hpp"
#include "loaded_arm.hpp"
#include "output.hpp"

namespace flexlink::tools {

int fmuCommand(const Arguments& a) {
  std::vector<Override> overrides;
  if (a.options.count("--model")) overrides.push_back({"model", a.options.at("--model")});
  overrides.insert(overrides.end(), a.overrides.begin(), a.overrides.end());
  const ArmFile file = readArmFile(a.file, overrides);
  const LoadedArm loaded(file, false, "");  // (a run's checks: damping, conditioning, located)
  const std::string output = option(a, "--output");
  if (output.empty()) throw InputError("flexlink fmu: missing -o ARM.fmu");
  if (std::filesystem::path(output).extension() != ".fmu")
    throw InputError("-o " + output + ": an FMU's file ends in .fmu");
  const std::string binary = fmu::fmuBinary();
  OutputFile out(output, file.inputs, "-o");
  PrivateDirectory directory;
  const TemporaryPath zipped(directory.file("arm.fmu"));
  const fmu::Written w =
      fmu::writeFmu(file, overrides, fmu::identifierOf(output), binary, zipped.path());
  endSetup();
  std::ifstream in(zipped.path(), std::ios::binary);
  out.stream() << in.rdbuf();
  out.commit();
  std::fprintf(stderr,
               "flexlink: FMU %s (FMI 2.0, model exchange and co-simulation, %d states, %d "
               "inputs) written to %s\n",
               w.modelIdentifier.c_str(), w.states, w.inputs, output.c_str());
  return 0;
}

}  // namespace flexlink::tools

#else  // built without libzip or a static yaml-cpp

namespace flexlink::tools {
int fmuCommand(const Arguments&) {
  throw InputError(
      "flexlink fmu: this flexlink was built without FMU support (it needs libzip and a static "
      "yaml-cpp: Debian's libzip-dev and libyaml-cpp-dev)");
}
}  // namespace flexlink::tools

#endif
