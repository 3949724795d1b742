// libFuzzer target of the override parser (`--set KEY=VALUE`, a sweep's keys): the input's first
// line is KEY, the rest VALUE, applied to a small arm file with aliases (so the copy-on-write
// path is fuzzed too) and to one without. Either the arm loads or the reader throws InputError;
// any other exception, a crash, a sanitizer report or the fuzzer's memory limit is a bug.
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>

#include "flexlink/io/arm_file.hpp"

namespace {

const char* const kArms[] = {
    // without aliases: overrides change the file's nodes in place
    "links:\n"
    "  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 1}\n"
    "  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 1}\n"
    "scenarios:\n"
    "  run: {torque: {type: constant, value: [0.1, 0.0]}, duration: 0.1, output_step: 0.01}\n",
    // with aliases: the path to the override is copied
    "link: &link {length: 0.5, density: 0.2, rigidity: 1.0, modes: 1}\n"
    "links: [*link, *link]\n"
    "scenarios:\n"
    "  run: {torque: {type: table, times: &t [0, 0.05], values: [[0, 0], [0.1, 0]]},\n"
    "        duration: 0.1, output_step: 0.01}\n",
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t newline = input.find('\n');
  const flexlink::tools::Override o{input.substr(0, newline),
                                    newline == std::string::npos ? "" : input.substr(newline + 1)};
  for (const char* arm : kArms) {
    try {
      (void)flexlink::tools::readArmText(arm, "fuzz.yaml", {o});
    } catch (const flexlink::tools::InputError&) {
    } catch (const std::exception& e) {
      std::cerr << "not an InputError: " << e.what() << "\n";
      std::abort();
    }
  }
  // the parser of --set's KEY=VALUE text itself
  try {
    (void)flexlink::tools::parseOverride(input);
  } catch (const flexlink::tools::InputError&) {
  }
  return 0;
}
