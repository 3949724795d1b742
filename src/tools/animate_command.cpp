// flexlink animate (commands.hpp): recorded runs as an HTML page (animation.hpp) or a strip of
// stills drawn by gnuplot (output.hpp).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "animation.hpp"
#include "commands.hpp"
#include "loaded_arm.hpp"
#include "output.hpp"

namespace flexlink::tools {

namespace {

bool endsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool isArmFile(const std::string& path) {
  return endsWith(path, ".yaml") || endsWith(path, ".yml");
}

/// The strip's times: 1..12 finite numbers, comma-separated.
std::vector<double> frameTimes(const std::string& text) {
  std::vector<double> times;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      times.push_back(std::stod(item, &used));
      if (used != item.size() || !std::isfinite(times.back())) throw std::invalid_argument("");
    } catch (const std::exception&) {
      throw InputError("option --frames: '" + item + "' is not a finite number of seconds");
    }
  }
  if (times.empty() || times.size() > 12)
    throw InputError("option --frames: expected 1 to 12 times, got " +
                     std::to_string(times.size()));
  return times;
}

const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};

/// The arm of every run at `times`, one panel per time, through gnuplot.
void drawStrip(const std::vector<ArmFrames>& runs, const std::vector<double>& times,
               const std::string& title, OutputFile& out) {
  double xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  for (const ArmFrames& r : runs) {
    for (std::size_t k = 0; k < r.xy.size(); k += 2) {
      xmin = std::min(xmin, r.xy[k]), xmax = std::max(xmax, r.xy[k]);
      ymin = std::min(ymin, r.xy[k + 1]), ymax = std::max(ymax, r.xy[k + 1]);
    }
  }
  const double pad = 0.05 * std::max({xmax - xmin, ymax - ymin, 1e-9});
  const std::vector<double> range = {xmin - pad, xmax + pad, ymin - pad, ymax + pad};
  // columns per (time, run): x, y of the links, then x, y of the hubs and the payload only
  std::size_t rowsNeeded = 0;
  for (const ArmFrames& r : runs)
    rowsNeeded = std::max(rowsNeeded, static_cast<std::size_t>(r.links * r.points));
  PrivateDirectory directory;
  const TemporaryPath data(directory.file("frames.csv"));
  std::vector<Panel> panels;
  {
    std::ofstream csv(data.path());
    csv.precision(9);
    int column = 0;
    std::string header;
    for (double t : times) {
      Panel p;
      p.title = "t = " + formatLimit(t) + " s";
      p.xlabel = "x [m]";
      p.ylabel = "y [m]";
      p.equalAxes = true;
      p.range = range;
      for (std::size_t r = 0; r < runs.size(); ++r) {
        const std::string colour = kColours[r % 8];
        p.xColumns.push_back(column + 1), p.yColumns.push_back(column + 2);
        p.labels.push_back(runs[r].label + " (" + runs[r].model + ")");
        p.styles.push_back("lines lw 2.5 lc rgb '" + colour + "'");
        p.xColumns.push_back(column + 3), p.yColumns.push_back(column + 4);
        p.labels.push_back("");
        p.styles.push_back("points pt 7 ps 1.2 lc rgb '" + colour + "'");
        column += 4;
        header += std::string(header.empty() ? "" : ",") + "x,y,mark_x,mark_y";
      }
      panels.push_back(p);
    }
    csv << header << "\n";
    for (std::size_t row = 0; row < rowsNeeded; ++row) {
      bool first = true;
      for (double t : times) {
        for (const ArmFrames& r : runs) {
          const std::size_t f = frameAt(r, t);
          const int link = static_cast<int>(row) / r.points, k = static_cast<int>(row) % r.points;
          std::string cells = "NaN,NaN,NaN,NaN";
          if (link < r.links) {
            const Eigen::Vector2d p = r.point(f, link, k);
            const bool mark = k == 0 || (link == r.links - 1 && k == r.points - 1);
            std::ostringstream c;
            c.precision(9);
            c << p.x() << "," << p.y() << ",";
            if (mark)
              c << p.x() << "," << p.y();
            else
              c << "NaN,NaN";
            cells = c.str();
          }
          csv << (first ? "" : ",") << cells;
          first = false;
        }
      }
      csv << "\n";
    }
    if (!csv.flush()) throw Error("cannot write the strip's data");
  }
  plotPanels(data.path(), panels, title, out,
             static_cast<int>(std::min<std::size_t>(times.size(), 4)));
}

}  // namespace

int animateCommand(const Arguments& a) {
  // the runs, each with the arm file named before it
  std::vector<std::pair<std::string, std::string>> runs;  // (arm file, CSV)
  std::string arm = a.file;
  bool armUsed = false;
  for (const std::string& item : a.more) {
    if (isArmFile(item)) {
      if (!armUsed) throw InputError("flexlink animate: " + arm + ": no RUN.csv after it");
      arm = item;
      armUsed = false;
      continue;
    }
    runs.emplace_back(arm, item);
    armUsed = true;
  }
  if (!armUsed) throw InputError("flexlink animate: " + arm + ": no RUN.csv after it");
  if (runs.size() > static_cast<std::size_t>(AnimationLimits::maxRuns))
    throw InputError("flexlink animate: " + std::to_string(runs.size()) + " runs, at most " +
                     std::to_string(AnimationLimits::maxRuns));
  int points = AnimationLimits::defaultPoints;
  if (a.options.count("--points")) {
    const double p = numberOption(a, "--points", 0);
    if (p != std::floor(p) || p < AnimationLimits::minPoints || p > AnimationLimits::maxPoints)
      throw InputError("option --points: expected a whole number in 2..100, got '" +
                       a.options.at("--points") + "'");
    points = static_cast<int>(p);
  }
  const std::string output = option(a, "--output");
  if (output.empty()) throw InputError("flexlink animate: missing -o VIEW.html");
  std::vector<double> times;
  if (a.options.count("--frames")) {
    times = frameTimes(a.options.at("--frames"));
    if (!endsWith(output, ".png") && !endsWith(output, ".svg"))
      throw InputError("-o " + output + ": with --frames the still must end in .png or .svg");
  } else if (!endsWith(output, ".html") && !endsWith(output, ".htm")) {
    throw InputError("-o " + output + ": the page must end in .html (or --frames for a still)");
  }
  // every arm file read once, with the overrides; every input protected from -o
  std::map<std::string, std::unique_ptr<LoadedArm>> arms;
  std::vector<std::string> inputs;
  for (const auto& [armPath, csv] : runs) {
    if (!arms.count(armPath)) {
      ArmFile file = readArmFile(armPath, a.overrides);
      inputs.insert(inputs.end(), file.inputs.begin(), file.inputs.end());
      arms[armPath] = std::make_unique<LoadedArm>(std::move(file), false, "");
    }
    inputs.push_back(csv);
  }
  OutputFile out(output, inputs, "-o");
  std::vector<ArmFrames> frames;
  std::map<std::string, int> seen;
  for (const auto& [armPath, csv] : runs) {
    const LoadedArm& loaded = *arms.at(armPath);
    RecordedRun run = readRecordedRun(csv, loaded.coordinateNames());
    run.q = loaded.linkColumns(run.q);
    std::string label = std::filesystem::path(csv).filename().string();
    if (++seen[label] > 1) label += " (" + std::to_string(seen[label]) + ")";
    frames.push_back(armFrames(loaded.dynamic(), run, label, points));
    throwIfInterrupted();
  }
  const ArmFile& first = arms.at(runs.front().first)->file();
  const std::string title =
      option(a, "--title", first.name.empty() ? std::string("flexlink") : first.name);
  endSetup();
  if (times.empty()) {
    out.stream() << animationPage(frames, title);
    out.commit();
  } else {
    drawStrip(frames, times, title, out);
  }
  std::size_t shown = 0;
  for (const ArmFrames& f : frames) shown += f.t.size();
  std::fprintf(stderr, "flexlink: %zu run%s (%zu frames) %s to %s\n", frames.size(),
               frames.size() == 1 ? "" : "s", shown, times.empty() ? "animated" : "drawn",
               output.c_str());
  return 0;
}

}  // namespace flexlink::tools
