// Parameter sweeps (docs/cli.md "Sweeps"): a sweep file lists variations of an arm file as key-path
// overrides (a grid or a list of runs) and the scalar results wanted; each case runs on its own
// and becomes one row of a table. Shared by `flexlink sweep` and the Python flexlink.sweep.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "flexlink/io/arm_file.hpp"

namespace flexlink::tools {

/// Bounds of a sweep file.
struct SweepLimits {
  static constexpr std::size_t maxCases = 100000;
  static constexpr std::size_t maxKeys = 32;
  static constexpr std::size_t maxValues = 10000;  ///< per grid key
};

/// A sweep file:
///   scenario: fig9                       # optional (default: the arm file's default)
///   grid:                                # every combination, the first key varying slowest
///     links[1].payload.mass: [0.0, 0.1]
///   runs:                                # or: a list of cases, each a map of overrides
///     - {model: nonlinear}
///   outputs: [peak_tip_deflection, frequencies]   # optional (default: all but the timings)
/// With both grid and runs, every run is combined with every grid point.
struct SweepSpec {
  std::string path;
  std::string scenario;
  std::vector<std::string> keys;  ///< override keys, in column order (runs' keys, then grid's)
  std::vector<std::vector<std::string>> gridValues;  ///< per grid key: values as YAML text
  std::vector<std::vector<Override>> runs;           ///< explicit cases (one empty if none)
  std::vector<std::string> gridKeys, outputs;
  std::vector<Override> base;  ///< applied to every case first (the CLI's --set)
  std::size_t cases() const;
  /// The overrides of case `index` (0 <= index < cases()).
  std::vector<Override> overrides(std::size_t index) const;
  /// Whether the outputs need a simulation (frequencies alone do not).
  bool simulates() const;
};

/// Reads and checks a sweep file / text; throws InputError with FILE:LINE:COL.
SweepSpec readSweepFile(const std::string& path);
SweepSpec readSweepText(const std::string& text, const std::string& path);

/// The names of every output a sweep may ask for, in table order.
const std::vector<std::string>& sweepOutputNames();

/// One case's row: its overrides' values, "ok" / "outside_model" (completed, beyond the model's
/// deflection limit: docs/models.md) / "failed" (the run stopped: the outputs up to then; or the
/// case failed otherwise, e.g. out of memory) / "invalid" (the case's arm or scenario was
/// refused), the outputs, and a message.
struct SweepRow {
  std::size_t index = 0;
  std::vector<std::string> values;
  std::string status, message;
  std::vector<double> results;  ///< in the order of sweepColumns(); NaN where not available
};

/// Result columns for an arm of `links` links (final_theta has one column per link).
std::vector<std::string> sweepColumns(const SweepSpec& spec, int links);
/// The CSV header: index, the keys, status, the result columns, message.
std::string sweepCsvHeader(const SweepSpec& spec, int links);
/// A row as CSV (numbers in shortest round-trip form, text quoted when needed).
std::string sweepCsvRow(const SweepRow& row);

/// Runs case `index` on the arm file text `armText` (named `armPath` in messages); never throws:
/// every failure of a case is its row ("invalid": refused; "failed": the run stopped, or out of
/// memory, or any other error; "outside_model": it completed beyond the model's deflection
/// limit, runner::validityWarning; "interrupted": `keepRunning` said false, the row is not one
/// of the table's). `links` fixes the columns: a case with another link count is invalid.
SweepRow runSweepCase(const std::string& armText, const std::string& armPath, const SweepSpec& spec,
                      std::size_t index, int links, const std::function<bool()>& keepRunning = {});

/// Cases [first, last) of `count` for shard `shard` of `shards` (contiguous blocks, so the shard
/// tables concatenated in order are the whole table).
std::pair<std::size_t, std::size_t> shardRange(std::size_t count, std::size_t shard,
                                               std::size_t shards);

}  // namespace flexlink::tools
