// Sweep cases (sweep.hpp): one case's run and its row.
#include "sweep.hpp"

#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <new>

#include "loaded_arm.hpp"

namespace flexlink::tools {
namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

SweepRow runSweepCase(const std::string& armText, const std::string& armPath, const SweepSpec& spec,
                      std::size_t index, int links, const std::function<bool()>& keepRunning) {
  SweepRow row;
  row.index = index;
  const std::vector<Override> overrides = spec.overrides(index);
  for (const auto& key : spec.keys) {
    std::string value;
    for (const auto& o : overrides)
      if (o.key == key) value = o.value;
    row.values.push_back(value);  // empty: this run leaves the key as the file has it
  }
  const std::vector<std::string> columns = sweepColumns(spec, links);
  row.results.assign(columns.size(), kNaN);
  try {
    const LoadedArm arm(readArmText(armText, armPath, overrides), true, spec.scenario);
    if (arm.links() != links) {
      throw InputError("the case has " + std::to_string(arm.links()) +
                       " links, the sweep's table columns are for " + std::to_string(links));
    }
    const DynamicArm& model = arm.dynamic();
    RunRequest request;
    request.scenario = spec.scenario;
    const Scenario scenario =
        runner::resolveScenario(arm.file(), links, arm.coordinates(), request);
    RunSummary summary;
    double wall = 0.0;
    if (spec.simulates()) {
      const auto start = std::chrono::steady_clock::now();
      summary = arm.summarize(request, keepRunning);
      wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    if (summary.stopped) {
      row.status = "interrupted";
      row.message = "stopped before its end";
      return row;
    }
    const std::string outside = runner::validityWarning(model.model(), summary);
    row.status = !summary.failure.empty() ? "failed" : outside.empty() ? "ok" : "outside_model";
    row.message = summary.failure.empty() ? outside : summary.failure;
    std::size_t c = 0;
    const bool ran = summary.samples > 0;
    const bool completed = ran && summary.failure.empty();
    for (const auto& o : spec.outputs) {
      if (o == "final_theta") {
        for (int i = 0; i < links; ++i) row.results[c++] = completed ? summary.finalQ(i) : kNaN;
      } else if (o == "final_tip") {
        row.results[c++] = completed ? summary.finalTip(0) : kNaN;
        row.results[c++] = completed ? summary.finalTip(1) : kNaN;
      } else if (o == "frequencies") {
        // arm-level modes with the joints clamped where the scenario starts (Sec. VI)
        try {
          // (elastic joints: the motors clamped at the held posture)
          const ArmModes modes =
              arm.elastic()
                  ? armModes(*arm.elastic(),
                             holdingEquilibrium(*arm.elastic(), scenario.q0.head(links)).q, true)
                  : runner::heldModes(model, scenario.q0.head(links), false).clamped;
          for (int k = 0; k < 3; ++k)
            row.results[c + k] = k < modes.frequencyHz.size() ? modes.frequencyHz(k) : kNaN;
        } catch (const Error& e) {
          row.message +=
              (row.message.empty() ? "" : "; ") + std::string("frequencies: ") + e.what();
        }
        c += 3;
      } else if (o == "link_frequencies") {
        for (int i = 0; i < links; ++i) {
          row.results[c++] = model.isFlexible(i) ? model.modeSet(i).omega()(0) / (2 * M_PI) : kNaN;
        }
      } else if (o == "peak_tip_deflection") {
        row.results[c++] = ran ? summary.peakTipDeflection : kNaN;
      } else if (o == "settling_time") {
        row.results[c++] = completed ? summary.settlingTime() : kNaN;
      } else if (o == "energy_change") {
        row.results[c++] = ran ? summary.energyChange : kNaN;
      } else if (o == "end_time") {
        row.results[c++] = summary.failure.empty() ? summary.endTime : summary.failureTime;
      } else if (o == "steps") {
        row.results[c++] = static_cast<double>(summary.stats.steps);
      } else if (o == "wall_seconds") {
        row.results[c++] = wall;
      }
    }
  } catch (const Error& e) {  // InputError, InvalidParameter, a setup failure
    row.status = "invalid";
    row.message = e.what();
    row.results.assign(columns.size(), kNaN);
  } catch (const std::bad_alloc&) {  // every failure of a case is a row, never the sweep's end
    row.status = "failed";
    row.message = "out of memory";
    row.results.assign(columns.size(), kNaN);
  } catch (const std::exception& e) {
    row.status = "failed";
    row.message = std::string("unexpected error: ") + e.what();
    row.results.assign(columns.size(), kNaN);
  } catch (...) {
    row.status = "failed";
    row.message = "unexpected error";
    row.results.assign(columns.size(), kNaN);
  }
  return row;
}

}  // namespace flexlink::tools
