// Files written by the CLI: atomically (temporary file, then rename), and gnuplot figures.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <vector>

namespace flexlink::tools {

/// Writes `path` through `write` into a temporary file beside it, renamed on success; on any
/// exception the temporary is removed and `path` is left untouched.
void writeAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

/// One panel of a figure: curves `y columns` against column `x` of a CSV data file.
struct Panel {
  std::string title, xlabel, ylabel;
  int xColumn = 1;
  std::vector<int> yColumns;  // 1-based CSV columns
  std::vector<std::string> labels;
  bool equalAxes = false;
};

/// Renders panels of `csv` (with a header row) to `output` (.png or .svg) with gnuplot.
void plotPanels(const std::string& csv, const std::vector<Panel>& panels, const std::string& title,
                const std::string& output, int columns);

}  // namespace flexlink::tools
