// libFuzzer target of the YAML arm-file reader: any input either loads or is rejected with an
// InputError; any other exception, a crash or a sanitizer report is a bug.
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>

#include "flexlink/io/arm_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > flexlink::tools::FileLimits::maxFileBytes) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const flexlink::tools::ArmFile file = flexlink::tools::readArmText(text, "fuzz.yaml");
    (void)file;
  } catch (const flexlink::tools::InputError&) {
  } catch (const std::exception& e) {
    std::cerr << "not an InputError: " << e.what() << "\n";
    std::abort();
  }
  return 0;
}
