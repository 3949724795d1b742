// The FMU binary through its C interface only, as an importer loads it (dlopen): two instances
// of different arms at once, 1000 instantiate / initialise / step / reset / free cycles each,
// and calls out of FMI's state machine, which must return fmi2Error and leave the instance
// usable. Under scripts/sanitize this runs with AddressSanitizer and LeakSanitizer: no leak
// and no invalid access on any path. Usage: fmu_lifecycle FMU_BINARY EXAMPLES_DIR WORK_DIR
#include <dlfcn.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "../../src/fmu/fmi2.hpp"

namespace {

namespace fs = std::filesystem;

int failures = 0;
int logged = 0;

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "FAILED: %s\n", what);
    ++failures;
  }
}

void logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String message, ...) {
  ++logged;
  (void)message;
}

const fmi2CallbackFunctions callbacks = {logger, nullptr, nullptr, nullptr, nullptr};

template <class F>
F symbol(void* library, const char* name) {
  void* found = dlsym(library, name);
  if (!found) {
    std::fprintf(stderr, "the FMU binary does not export %s\n", name);
    std::exit(1);
  }
  return reinterpret_cast<F>(found);
}

/// resources/ of an FMU for `arm` (as `flexlink fmu` writes it), its GUID "{test-N}".
std::string resources(const fs::path& work, const fs::path& arm, int n) {
  const fs::path dir = work / ("arm" + std::to_string(n)) / "resources";
  fs::create_directories(dir);
  fs::copy_file(arm, dir / "arm.yaml", fs::copy_options::overwrite_existing);
  std::ofstream(dir / "overrides.txt") << "";
  std::ofstream(dir / "guid.txt") << "{test-" << n << "}\n";
  return "file://" + dir.string();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: fmu_lifecycle FMU_BINARY EXAMPLES_DIR WORK_DIR\n");
    return 2;
  }
  void* library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (!library) {
    std::fprintf(stderr, "dlopen: %s\n", dlerror());
    return 1;
  }
  using Instantiate = fmi2Component (*)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                        const fmi2CallbackFunctions*, fmi2Boolean, fmi2Boolean);
  using Call = fmi2Status (*)(fmi2Component);
  using Setup =
      fmi2Status (*)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real);
  using Step = fmi2Status (*)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean);
  using SetReal =
      fmi2Status (*)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Real[]);
  using GetReal = fmi2Status (*)(fmi2Component, const fmi2ValueReference[], size_t, fmi2Real[]);
  using SetInteger =
      fmi2Status (*)(fmi2Component, const fmi2ValueReference[], size_t, const fmi2Integer[]);
  using Free = void (*)(fmi2Component);
  const auto instantiate = symbol<Instantiate>(library, "fmi2Instantiate");
  const auto setup = symbol<Setup>(library, "fmi2SetupExperiment");
  const auto enter = symbol<Call>(library, "fmi2EnterInitializationMode");
  const auto leave = symbol<Call>(library, "fmi2ExitInitializationMode");
  const auto terminate = symbol<Call>(library, "fmi2Terminate");
  const auto reset = symbol<Call>(library, "fmi2Reset");
  const auto doStep = symbol<Step>(library, "fmi2DoStep");
  const auto setReal = symbol<SetReal>(library, "fmi2SetReal");
  const auto getReal = symbol<GetReal>(library, "fmi2GetReal");
  const auto setInteger = symbol<SetInteger>(library, "fmi2SetInteger");
  const auto freeInstance = symbol<Free>(library, "fmi2FreeInstance");

  const fs::path examples = argv[2], work = argv[3];
  const std::string paper = resources(work, examples / "de_luca_siciliano_1991.yaml", 1);
  const std::string three = resources(work, examples / "three_link.yaml", 2);

  // wrong GUID, bad location, null callbacks: refused without a leak
  check(!instantiate("x", fmi2CoSimulation, "{wrong}", paper.c_str(), &callbacks, 0, 0),
        "a wrong GUID is refused");
  check(!instantiate("x", fmi2CoSimulation, "{test-1}", "http://x", &callbacks, 0, 0),
        "a non-file resource location is refused");
  check(!instantiate("x", fmi2CoSimulation, "{test-1}", paper.c_str(), nullptr, 0, 0),
        "no callbacks is refused");

  const auto cycle = [&](const std::string& where, const char* guid) {
    fmi2Component c = instantiate("cycle", fmi2CoSimulation, guid, where.c_str(), &callbacks, 0, 0);
    if (!c) return check(false, "instantiate");
    check(setup(c, 0, 0.0, 0.0, 0, 0.0) == fmi2OK, "setup");
    check(enter(c) == fmi2OK && leave(c) == fmi2OK, "initialise");
    check(doStep(c, 0.0, 0.01, fmi2True) == fmi2OK, "step");
    check(reset(c) == fmi2OK, "reset");
    freeInstance(c);
  };
  for (int k = 0; k < 1000; ++k) {
    cycle(paper, "{test-1}");
    cycle(three, "{test-2}");
  }

  // Co-Simulation by CVODE: the stepper made at the first step, kept across steps, dropped by
  // reset and by free. The paper's arm: integrator is value reference 4 N + n + (n + 3) + 4 = 35
  // (src/fmu/fmu_layout.hpp, N = 6 coordinates, n = 2 links).
  const fmi2ValueReference integrator[] = {35};
  const fmi2Integer bdf[] = {2};
  for (int k = 0; k < 200; ++k) {
    fmi2Component c =
        instantiate("cvode", fmi2CoSimulation, "{test-1}", paper.c_str(), &callbacks, 0, 0);
    if (!c) {
      check(false, "instantiate");
      break;
    }
    check(setInteger(c, integrator, 1, bdf) == fmi2OK, "integrator = cvode_bdf");
    check(setup(c, 1, 1e-9, 0.0, 0, 0.0) == fmi2OK, "setup with a tolerance");
    check(enter(c) == fmi2OK && leave(c) == fmi2OK, "initialise");
    check(doStep(c, 0.0, 0.01, fmi2True) == fmi2OK && doStep(c, 0.01, 0.01, fmi2True) == fmi2OK,
          "two CVODE steps");
    check(reset(c) == fmi2OK, "reset");
    if (k % 2) {  // after a reset: the start values again, CVODE made again at the first step
      check(setInteger(c, integrator, 1, bdf) == fmi2OK, "integrator after reset");
      check(enter(c) == fmi2OK && leave(c) == fmi2OK, "initialise after reset");
      check(doStep(c, 0.0, 0.01, fmi2True) == fmi2OK, "a CVODE step after reset");
    }
    freeInstance(c);
  }

  // two arms at once, and calls out of sequence
  fmi2Component a = instantiate("a", fmi2CoSimulation, "{test-1}", paper.c_str(), &callbacks, 0, 0);
  fmi2Component b =
      instantiate("b", fmi2ModelExchange, "{test-2}", three.c_str(), &callbacks, 0, 0);
  check(a && b, "two instances");
  const int before = logged;
  check(doStep(a, 0.0, 0.01, fmi2True) == fmi2Error, "doStep before initialisation is an error");
  check(leave(a) == fmi2Error, "leaving initialisation before entering it is an error");
  check(doStep(b, 0.0, 0.01, fmi2True) == fmi2Error,
        "doStep on a Model Exchange instance is an error");
  check(logged > before, "the errors are logged");
  check(enter(a) == fmi2OK && leave(a) == fmi2OK, "a initialises after the refused calls");
  const fmi2ValueReference bad[] = {100000};
  const fmi2Real one[] = {1.0}, nan[] = {std::numeric_limits<double>::quiet_NaN()};
  const fmi2ValueReference first[] = {0};
  fmi2Real value[1] = {0.0};
  check(setReal(a, bad, 1, one) == fmi2Error, "an unknown value reference is an error");
  check(setReal(a, first, 1, nan) == fmi2Error, "NaN is refused");
  check(getReal(a, bad, 1, value) == fmi2Error, "reading an unknown reference is an error");
  check(doStep(a, 0.5, 0.01, fmi2True) == fmi2Error, "a communication point not the FMU's time");
  check(doStep(a, 0.0, -1.0, fmi2True) == fmi2Error, "a negative step");
  check(doStep(a, 0.0, 0.01, fmi2True) == fmi2OK, "a still steps");
  check(terminate(a) == fmi2OK && doStep(a, 0.01, 0.01, fmi2True) == fmi2Error,
        "no step after terminate");
  check(enter(b) == fmi2OK && leave(b) == fmi2OK && terminate(b) == fmi2OK, "b's lifecycle");
  freeInstance(a);
  freeInstance(b);
  freeInstance(nullptr);  // (allowed: nothing happens)
  check(reset(nullptr) == fmi2Error && doStep(nullptr, 0, 0.1, fmi2True) == fmi2Error,
        "a null instance is an error");
  dlclose(library);
  if (failures == 0) std::printf("fmu_lifecycle: all checks passed (%d messages logged)\n", logged);
  return failures == 0 ? 0 : 1;
}
