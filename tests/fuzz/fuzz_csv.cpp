// libFuzzer target of the torque CSV reader: the input is written to a file that a two-link arm
// names as its torque (held and linear interpolation); either the arm loads or the reader throws
// InputError; any other exception, a crash or a sanitizer report is a bug.
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "flexlink/io/arm_file.hpp"

namespace {

/// A file of this process's own (removed at exit).
const std::string& csvPath() {
  static const std::string path = [] {
    char pattern[] = "/tmp/flexlink_fuzz_csv.XXXXXX";
    const int fd = ::mkstemp(pattern);
    if (fd < 0) std::abort();
    ::close(fd);
    std::atexit([] { ::unlink(csvPath().c_str()); });
    return std::string(pattern);
  }();
  return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  {
    std::ofstream out(csvPath(), std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  for (const char* interpolation : {"hold", "linear"}) {
    const std::string arm =
        "links:\n"
        "  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 1}\n"
        "  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 0}\n"
        "scenarios:\n"
        "  run:\n"
        "    torque: {type: csv, file: '" +
        csvPath() + "', interpolation: " + interpolation +
        "}\n"
        "    duration: 0.1\n"
        "    output_step: 0.01\n";
    try {
      (void)flexlink::tools::readArmText(arm, "<fuzz>");
    } catch (const flexlink::tools::InputError&) {
    } catch (const std::exception& e) {
      std::cerr << "not an InputError: " << e.what() << "\n";
      std::abort();
    }
  }
  return 0;
}
