// One Model Exchange derivative evaluation through the FMU's C interface (dlopen, as an
// importer calls it: fmi2SetContinuousStates + fmi2GetDerivatives) against the library's
// forward dynamics of the same arm in the same process: the FMI layer's overhead
// (target <= 1.5x for the paper's arm). Built with the benchmarks and the tools:
//   build/bench/bench/flexlink_bench_fmu
#include <benchmark/benchmark.h>
#include <dlfcn.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

#include "../src/fmu/fmi2.hpp"
#include "flexlink/flexlink.hpp"

namespace {

namespace fs = std::filesystem;

void logger(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...) {}
const fmi2CallbackFunctions callbacks = {logger, nullptr, nullptr, nullptr, nullptr};

using SetStates = fmi2Status (*)(fmi2Component, const fmi2Real[], size_t);
using GetDerivatives = fmi2Status (*)(fmi2Component, fmi2Real[], size_t);

/// The paper's arm as an ME instance of the FMU binary, in continuous-time mode.
struct Loaded {
  void* library = nullptr;
  fmi2Component instance = nullptr;
  SetStates setStates = nullptr;
  GetDerivatives getDerivatives = nullptr;

  Loaded() {
    library = dlopen(FLEXLINK_FMU_BINARY, RTLD_NOW | RTLD_LOCAL);
    if (!library) throw std::runtime_error(dlerror());
    const fs::path dir = fs::temp_directory_path() / "flexlink_bench_fmu" / "resources";
    fs::create_directories(dir);
    fs::copy_file(fs::path(FLEXLINK_SOURCE_DIR) / "examples/de_luca_siciliano_1991.yaml",
                  dir / "arm.yaml", fs::copy_options::overwrite_existing);
    std::ofstream(dir / "overrides.txt") << "";
    std::ofstream(dir / "guid.txt") << "{bench}\n";
    using Instantiate = fmi2Component (*)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                          const fmi2CallbackFunctions*, fmi2Boolean, fmi2Boolean);
    using Call = fmi2Status (*)(fmi2Component);
    const auto get = [&](const char* name) {
      void* f = dlsym(library, name);
      if (!f) throw std::runtime_error(name);
      return f;
    };
    const std::string location = "file://" + dir.string();
    instance = reinterpret_cast<Instantiate>(get("fmi2Instantiate"))(
        "bench", fmi2ModelExchange, "{bench}", location.c_str(), &callbacks, 0, 0);
    if (!instance) throw std::runtime_error("fmi2Instantiate failed");
    for (const char* step : {"fmi2EnterInitializationMode", "fmi2ExitInitializationMode",
                             "fmi2EnterContinuousTimeMode"})
      if (reinterpret_cast<Call>(get(step))(instance) != fmi2OK) throw std::runtime_error(step);
    setStates = reinterpret_cast<SetStates>(get("fmi2SetContinuousStates"));
    getDerivatives = reinterpret_cast<GetDerivatives>(get("fmi2GetDerivatives"));
  }
};

/// 256 states of the paper's arm where B is positive definite (small deflections).
std::vector<Eigen::Matrix<double, 12, 1>> states() {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> angle(-1.0, 1.0), deflection(-0.01, 0.01), rate(-1.0, 1.0);
  std::vector<Eigen::Matrix<double, 12, 1>> pool(256);
  for (auto& x : pool) {
    for (int k = 0; k < 2; ++k) x(k) = angle(random);
    for (int k = 2; k < 6; ++k) x(k) = deflection(random);
    for (int k = 6; k < 12; ++k) x(k) = rate(random);
  }
  return pool;
}

void BM_FMU_GetDerivatives_2x2(benchmark::State& state) {
  static Loaded fmu;
  const auto pool = states();
  Eigen::Matrix<double, 12, 1> dx;
  std::size_t k = 0;
  for (auto _ : state) {
    fmu.setStates(fmu.instance, pool[k].data(), 12);
    if (fmu.getDerivatives(fmu.instance, dx.data(), 12) != fmi2OK) state.SkipWithError("fmi2Error");
    benchmark::DoNotOptimize(dx);
    k = (k + 1) & 255;
  }
}
BENCHMARK(BM_FMU_GetDerivatives_2x2);

// The FMU evaluates a DynamicArm (its sizes are read at instantiation): the same call here.
void BM_ForwardDynamics_Dynamic_2x2(benchmark::State& state) {
  const flexlink::DynamicArm arm(flexlink::deLucaSiciliano1991Arm());
  auto data = flexlink::createData(arm);
  const auto pool = states();
  const Eigen::VectorXd u = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd q(6), qd(6);
  std::size_t k = 0;
  for (auto _ : state) {
    q = pool[k].head<6>();
    qd = pool[k].tail<6>();
    benchmark::DoNotOptimize(flexlink::forwardDynamics(arm, data, q, qd, u));
    benchmark::DoNotOptimize(data.qdd);
    k = (k + 1) & 255;
  }
}
BENCHMARK(BM_ForwardDynamics_Dynamic_2x2);

void BM_ForwardDynamics_Fixed_2x2(benchmark::State& state) {
  const flexlink::Arm<2, 2> arm(flexlink::deLucaSiciliano1991Arm());
  auto data = flexlink::createData(arm);
  const auto pool = states();
  const Eigen::Vector2d u = Eigen::Vector2d::Zero();
  std::size_t k = 0;
  for (auto _ : state) {
    const flexlink::Arm<2, 2>::Vector q = pool[k].head<6>(), qd = pool[k].tail<6>();
    benchmark::DoNotOptimize(flexlink::forwardDynamics(arm, data, q, qd, u));
    benchmark::DoNotOptimize(data.qdd);
    k = (k + 1) & 255;
  }
}
BENCHMARK(BM_ForwardDynamics_Fixed_2x2);

}  // namespace

BENCHMARK_MAIN();
