// libFuzzer target of the sweep-file reader: any input is a sweep or an InputError, and the
// overrides of its first cases load a small arm or are InputErrors; any other exception, a
// crash, a sanitizer report or the fuzzer's memory limit is a bug.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>

#include "../../src/tools/sweep.hpp"

namespace {

const char* const kArm =
    "links:\n"
    "  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 1}\n"
    "scenarios:\n"
    "  run: {torque: {type: constant, value: [0.1]}, duration: 0.1, output_step: 0.01}\n";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > flexlink::tools::FileLimits::maxFileBytes) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flexlink::tools::SweepSpec spec = flexlink::tools::readSweepText(text, "fuzz.sweep.yaml");
    for (std::size_t i = 0; i < std::min<std::size_t>(spec.cases(), 4); ++i) {
      try {
        (void)flexlink::tools::readArmText(kArm, "arm.yaml", spec.overrides(i));
      } catch (const flexlink::tools::InputError&) {
      }
    }
  } catch (const flexlink::tools::InputError&) {
  } catch (const std::exception& e) {
    std::cerr << "not an InputError: " << e.what() << "\n";
    std::abort();
  }
  return 0;
}
