// Loads ARM.yaml with the installed reader and builds its arm: prints the first frequency.
#include <cmath>
#include <cstdio>
#include <flexlink/flexlink.hpp>
#include <flexlink/io/arm_file.hpp>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  try {
    const flexlink::tools::ArmFile file = flexlink::tools::readArmFile(argv[1]);
    const flexlink::DynamicArm arm(file.arm);
    const double f11 = arm.modeSet(0).frequencyHz()(0);
    std::printf("%s: %zu scenarios, f11 = %.2f Hz\n", file.name.c_str(), file.scenarios.size(),
                f11);
    return std::abs(f11 - 0.48) < 0.005 && file.scenarios.size() == 6 ? 0 : 1;
  } catch (const flexlink::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
