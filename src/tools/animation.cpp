// The deformed arm of recorded runs (animation.hpp).
#include "animation.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace flexlink::tools {

namespace {

/// The cells of one CSV line (no quoting: the CLI writes none), with their 1-based columns.
struct Cell {
  std::string_view text;
  int column;
};
std::vector<Cell> cellsOf(std::string_view line) {
  std::vector<Cell> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? line.size() : comma;
    std::string_view cell = line.substr(start, end - start);
    while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
    while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t' || cell.back() == '\r'))
      cell.remove_suffix(1);
    cells.push_back({cell, static_cast<int>(start) + 1});
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

/// The JSON string of `text`, safe inside a <script> element: quotes, backslashes and control
/// characters escaped, and '<', '>', '&' as \u escapes (no "</script>" can end the element).
std::string jsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || c == '<' || c == '>' || c == '&' || u == 0x7f) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", u);
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

/// `value` with 6 decimals, trailing zeros dropped (the shapes to a micrometre).
void appendFixed(std::string& out, double value) {
  char buffer[32];
  int length = std::snprintf(buffer, sizeof buffer, "%.6f", value);
  while (length > 1 && buffer[length - 1] == '0') --length;
  if (length > 1 && buffer[length - 1] == '.') --length;
  if (length == 2 && buffer[0] == '-' && buffer[1] == '0') {  // "-0"
    buffer[0] = '0';
    length = 1;
  }
  out.append(buffer, static_cast<std::size_t>(length));
}

void appendList(std::string& out, const std::vector<double>& values, std::size_t from,
                std::size_t count) {
  out += '[';
  for (std::size_t k = 0; k < count; ++k) {
    if (k) out += ',';
    appendFixed(out, values[from + k]);
  }
  out += ']';
}

const char* const kPage = R"PAGE(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="generator" content="flexlink animate">
<title></title>
<style>
  body { font: 14px sans-serif; margin: 16px; color: #222; }
  #view { border: 1px solid #bbb; background: #fff; display: block; }
  #controls { margin: 8px 0; display: flex; gap: 12px; align-items: center; }
  #slider { width: 420px; }
  #legend { list-style: none; padding: 0; margin: 4px 0; }
  #legend li { margin: 2px 0; }
  .swatch { display: inline-block; width: 14px; height: 14px; margin-right: 6px;
            vertical-align: middle; }
  #readout { font-family: monospace; white-space: pre; }
</style>
</head>
<body>
<h3 id="title"></h3>
<canvas id="view" width="720" height="720"></canvas>
<div id="controls">
  <button id="play" type="button">Play</button>
  <label>speed <select id="speed">
    <option value="0.1">0.1x</option><option value="0.25">0.25x</option>
    <option value="0.5">0.5x</option><option value="1" selected>1x</option>
    <option value="2">2x</option><option value="4">4x</option>
  </select></label>
  <input id="slider" type="range">
  <span id="time"></span>
</div>
<ul id="legend"></ul>
<div id="readout"></div>
<script type="application/json" id="flexlink-data">@DATA@</script>
<script>
"use strict";
window.addEventListener("error", (e) => {  // (the browser test reads them from the DOM)
  document.body.dataset.errors = (document.body.dataset.errors || "") + e.message + "\n";
});
(function () {
  const data = JSON.parse(document.getElementById("flexlink-data").textContent);
  const colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                   "#e377c2", "#17becf"];
  const canvas = document.getElementById("view"), ctx = canvas.getContext("2d");
  const slider = document.getElementById("slider"), playButton = document.getElementById("play");
  const speed = document.getElementById("speed");
  const W = canvas.width, H = canvas.height, margin = 40;
  document.title = data.title;
  document.getElementById("title").textContent = data.title;
  // the view: every point of every frame inside, equal scales, y up
  let xmin = 0, xmax = 0, ymin = 0, ymax = 0;
  for (const run of data.runs) for (const frame of run.xy) for (let k = 0; k < frame.length; k += 2) {
    xmin = Math.min(xmin, frame[k]); xmax = Math.max(xmax, frame[k]);
    ymin = Math.min(ymin, frame[k + 1]); ymax = Math.max(ymax, frame[k + 1]);
  }
  const span = Math.max(xmax - xmin, ymax - ymin, 1e-9);
  const scale = (W - 2 * margin) / span;
  const x0 = margin + ((W - 2 * margin) - (xmax - xmin) * scale) / 2 - xmin * scale;
  const y0 = H - margin - ((H - 2 * margin) - (ymax - ymin) * scale) / 2 + ymin * scale;
  const px = (x, y) => [x0 + x * scale, y0 - y * scale];
  let t0 = Infinity, t1 = -Infinity, dt = Infinity;
  for (const run of data.runs) {
    t0 = Math.min(t0, run.t[0]); t1 = Math.max(t1, run.t[run.t.length - 1]);
    for (let k = 1; k < run.t.length; ++k) dt = Math.min(dt, run.t[k] - run.t[k - 1]);
  }
  if (!isFinite(dt)) dt = 1e-3;
  slider.min = t0; slider.max = t1; slider.step = dt; slider.value = t0;
  const legend = document.getElementById("legend");
  data.runs.forEach((run, r) => {
    const item = document.createElement("li"), swatch = document.createElement("span");
    swatch.className = "swatch"; swatch.style.background = colours[r % colours.length];
    item.appendChild(swatch);
    item.appendChild(document.createTextNode(run.label + " (" + run.model + ")"));
    legend.appendChild(item);
  });
  function frameAt(run, t) {  // the last sample at or before t
    let lo = 0, hi = run.t.length - 1;
    if (t <= run.t[0]) return 0;
    while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (run.t[mid] <= t) lo = mid; else hi = mid - 1; }
    return lo;
  }
  let time = t0;
  function draw(t) {
    time = Math.min(Math.max(t, t0), t1);
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    ctx.strokeStyle = "#ddd"; ctx.lineWidth = 1; ctx.beginPath();
    const [ax, ay] = px(0, 0);
    ctx.moveTo(0, ay); ctx.lineTo(W, ay); ctx.moveTo(ax, 0); ctx.lineTo(ax, H); ctx.stroke();
    const box = canvas.getBoundingClientRect();
    const state = {t: time, view: {x0: x0, y0: y0, scale: scale},
                   canvas: [box.left + window.scrollX + canvas.clientLeft,
                            box.top + window.scrollY + canvas.clientTop], runs: []};
    let text = "t = " + time.toFixed(4) + " s\n";
    data.runs.forEach((run, r) => {
      const f = frameAt(run, time), xy = run.xy[f], colour = colours[r % colours.length];
      const perLink = 2 * run.points;
      ctx.strokeStyle = colour; ctx.lineWidth = 3; ctx.lineJoin = "round"; ctx.beginPath();
      for (let k = 0; k < xy.length; k += 2) {
        const [u, v] = px(xy[k], xy[k + 1]);
        if (k === 0) ctx.moveTo(u, v); else ctx.lineTo(u, v);
      }
      ctx.stroke();
      for (let i = 0; i < run.links; ++i) {  // hubs: rings at each link's base
        const [u, v] = px(xy[i * perLink], xy[i * perLink + 1]);
        ctx.beginPath(); ctx.arc(u, v, 6, 0, 2 * Math.PI);
        ctx.fillStyle = "#fff"; ctx.fill(); ctx.lineWidth = 2; ctx.stroke();
      }
      const tip = px(xy[xy.length - 2], xy[xy.length - 1]);  // payload: a filled disc
      ctx.beginPath(); ctx.arc(tip[0], tip[1], 7, 0, 2 * Math.PI);
      ctx.fillStyle = colour; ctx.fill();
      const y = run.tip_deflection[f];
      state.runs.push({frame: f, t: run.t[f], tip: [xy[xy.length - 2], xy[xy.length - 1]],
                       tip_px: tip, tip_deflection: y});
      text += run.label + ": tip deflections " +
              y.map((v, i) => "y" + (i + 1) + " = " + (1000 * v).toFixed(2) + " mm").join(", ") + "\n";
    });
    document.getElementById("time").textContent = "t = " + time.toFixed(3) + " s";
    document.getElementById("readout").textContent = text;
    slider.value = time;
    document.body.dataset.state = JSON.stringify(state);
  }
  let playing = false, last = null;
  function step(now) {
    if (!playing) return;
    if (last !== null) {
      let t = time + (now - last) / 1000 * Number(speed.value);
      if (t > t1) t = t0 + (t - t1) % Math.max(t1 - t0, 1e-9);
      draw(t);
    }
    last = now;
    requestAnimationFrame(step);
  }
  function setPlaying(on) {
    playing = on; last = null; playButton.textContent = on ? "Pause" : "Play";
    if (on) requestAnimationFrame(step);
  }
  playButton.addEventListener("click", () => setPlaying(!playing));
  slider.addEventListener("input", () => { setPlaying(false); draw(Number(slider.value)); });
  window.flexlinkView = {setTime: (t) => { setPlaying(false); draw(t); }, play: () => setPlaying(true),
                         pause: () => setPlaying(false), range: [t0, t1]};
  const wanted = /[#&]t=([-+0-9.eE]+)/.exec(window.location.hash);
  draw(wanted ? Number(wanted[1]) : t0);
})();
</script>
</body>
</html>
)PAGE";

}  // namespace

RecordedRun readRecordedRun(const std::string& path, const std::vector<std::string>& coordinates,
                            std::size_t maxFrames) {
  const auto bad = [&](std::size_t line, int column, const std::string& why) {
    throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + why);
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the run's CSV");
  in.seekg(0, std::ios::end);
  const auto bytes = static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0));
  if (bytes > AnimationLimits::maxCsvBytes)
    throw InputError(path + ": the run's CSV is larger than 2 GiB");
  in.seekg(0);
  // the header: t, then every coordinate somewhere
  std::string line;
  if (!std::getline(in, line)) bad(1, 1, "empty file: expected a header row t,theta1,...");
  const std::vector<Cell> header = cellsOf(line);
  if (header[0].text != "t")
    bad(1, 1, "expected the header of a run (flexlink simulate's CSV: t,theta1,...)");
  std::vector<int> columnOf;  // coordinate -> cell index
  for (const std::string& name : coordinates) {
    int found = -1;
    for (std::size_t c = 0; c < header.size(); ++c)
      if (header[c].text == name) found = static_cast<int>(c);
    if (found < 0)
      bad(1, 1,
          "no column " + name + " (the arm's coordinates are " + coordinates.front() + ".." +
              coordinates.back() + "; was the run made with this arm file?)");
    columnOf.push_back(found);
  }
  // and no other coordinate: a run of another arm would be drawn with the wrong shapes
  std::size_t named = 0;
  for (const Cell& c : header) {
    const std::string_view h = c.text;
    const bool theta = h.size() > 5 && h.substr(0, 5) == "theta" &&
                       h.find_first_not_of("0123456789", 5) == std::string_view::npos;
    const bool delta = h.size() > 5 && h.substr(0, 5) == "delta" &&
                       h.find_first_not_of("0123456789_", 5) == std::string_view::npos;
    if (theta || delta) ++named;
  }
  if (named != coordinates.size())
    bad(1, 1,
        "the run has " + std::to_string(named) + " coordinate columns, the arm " +
            std::to_string(coordinates.size()) + " (" + coordinates.front() + ".." +
            coordinates.back() + "); was the run made with this arm file?");
  // count the data rows, then keep every stride-th (and the last)
  std::size_t rows = 0;
  while (std::getline(in, line))
    if (!line.empty() && line != "\r") ++rows;
  if (rows == 0) bad(2, 1, "no samples after the header");
  const std::size_t keep = std::max<std::size_t>(2, maxFrames);
  const std::size_t stride = rows <= keep ? 1 : (rows - 1 + keep - 2) / (keep - 1);
  in.clear();
  in.seekg(0);
  std::getline(in, line);
  RecordedRun run;
  run.path = path;
  run.rows = rows;
  std::vector<double> q;
  std::size_t lineNumber = 1, row = 0;
  double previous = -INFINITY;
  while (std::getline(in, line)) {
    ++lineNumber;
    if (line.empty() || line == "\r") continue;
    const std::vector<Cell> cells = cellsOf(line);
    if (cells.size() != header.size())
      bad(lineNumber, 1,
          "expected " + std::to_string(header.size()) + " cells as in the header, got " +
              std::to_string(cells.size()));
    const auto number = [&](const Cell& cell) {
      double v = 0.0;
      const auto* first = cell.text.data();
      const auto* last = first + cell.text.size();
      const auto [end, ec] = std::from_chars(first, last, v);
      if (cell.text.empty() || ec != std::errc() || end != last || !std::isfinite(v))
        bad(lineNumber, cell.column,
            "expected a finite number, got '" + std::string(cell.text.substr(0, 40)) + "'");
      return v;
    };
    const double t = number(cells[0]);
    if (!(t > previous)) bad(lineNumber, cells[0].column, "the times must increase");
    previous = t;
    const bool kept = row % stride == 0 || row + 1 == rows;
    ++row;
    if (!kept) continue;
    run.t.push_back(t);
    for (int c : columnOf) q.push_back(number(cells[static_cast<std::size_t>(c)]));
  }
  const auto n = static_cast<Eigen::Index>(coordinates.size());
  run.q = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      q.data(), static_cast<Eigen::Index>(run.t.size()), n);
  return run;
}

RecordedRun recordedRun(const std::string& name, const Eigen::VectorXd& t, const Eigen::MatrixXd& q,
                        std::size_t maxFrames) {
  const auto rows = static_cast<std::size_t>(t.size());
  if (rows == 0 || static_cast<std::size_t>(q.rows()) != rows)
    throw DimensionMismatch(name +
                            ": expected as many rows of q as times (and at least one), got " +
                            std::to_string(q.rows()) + " and " + std::to_string(rows));
  for (std::size_t k = 0; k < rows; ++k) {
    const auto row = static_cast<Eigen::Index>(k);
    if (!std::isfinite(t(row)) || (k > 0 && !(t(row) > t(row - 1))))
      throw InvalidParameter(name + ": t[" + std::to_string(k) +
                             "] = " + flexlink::detail::formatValue(t(row)) +
                             ": the times must be finite and increase");
    if (!q.row(row).allFinite())
      throw InvalidParameter(name + ": q[" + std::to_string(k) + "] is not finite");
  }
  const std::size_t keep = std::max<std::size_t>(2, maxFrames);
  const std::size_t stride = rows <= keep ? 1 : (rows - 1 + keep - 2) / (keep - 1);
  RecordedRun run;
  run.path = name;
  run.rows = rows;
  std::vector<Eigen::Index> kept;
  for (std::size_t k = 0; k < rows; ++k)
    if (k % stride == 0 || k + 1 == rows) kept.push_back(static_cast<Eigen::Index>(k));
  run.q.resize(static_cast<Eigen::Index>(kept.size()), q.cols());
  for (std::size_t k = 0; k < kept.size(); ++k) {
    run.t.push_back(t(kept[k]));
    run.q.row(static_cast<Eigen::Index>(k)) = q.row(kept[k]);
  }
  return run;
}

ArmFrames armFrames(const DynamicArm& arm, const RecordedRun& run, const std::string& label,
                    int points) {
  if (points < AnimationLimits::minPoints || points > AnimationLimits::maxPoints)
    throw InvalidParameter("points = " + std::to_string(points) + ": expected " +
                           std::to_string(AnimationLimits::minPoints) + ".." +
                           std::to_string(AnimationLimits::maxPoints) + " per link");
  if (run.q.cols() != arm.coordinates())
    throw DimensionMismatch("the run has " + std::to_string(run.q.cols()) +
                            " coordinates, the arm " + std::to_string(arm.coordinates()));
  ArmFrames f;
  f.label = label;
  f.model = modelName(arm.model());
  f.links = arm.links();
  f.points = points;
  f.t = run.t;
  const std::size_t frames = run.t.size();
  f.xy.reserve(frames * static_cast<std::size_t>(f.links * points) * 2);
  f.tipDeflection.reserve(frames * static_cast<std::size_t>(f.links));
  for (std::size_t k = 0; k < frames; ++k) {
    const Eigen::VectorXd q = run.q.row(static_cast<Eigen::Index>(k)).transpose();
    for (int i = 0; i < f.links; ++i) {
      const double l = arm.link(i).length;
      for (int p = 0; p < points; ++p) {
        const Eigen::Vector2d r = pointPosition(arm, i, l * p / (points - 1), q);
        if (!r.allFinite())
          throw NumericalFailure(run.path + ": the shape of link " + std::to_string(i + 1) +
                                 " at t = " + std::to_string(run.t[k]) + " s is not finite");
        f.xy.push_back(r.x());
        f.xy.push_back(r.y());
      }
    }
    const Eigen::VectorXd y = tipDeflections(arm, q);
    f.tipDeflection.insert(f.tipDeflection.end(), y.data(), y.data() + y.size());
  }
  return f;
}

std::size_t frameAt(const ArmFrames& run, double t) noexcept {
  const auto after = std::upper_bound(run.t.begin(), run.t.end(), t);
  return after == run.t.begin() ? 0 : static_cast<std::size_t>(after - run.t.begin()) - 1;
}

std::string animationPage(const std::vector<ArmFrames>& runs, const std::string& title) {
  if (runs.empty()) throw InvalidParameter("runs: expected at least one run to animate");
  std::string data = "{\"title\":" + jsonString(title) + ",\"runs\":[";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const ArmFrames& run = runs[r];
    data += (r ? "," : "");
    data += "{\"label\":" + jsonString(run.label) + ",\"model\":" + jsonString(run.model) +
            ",\"links\":" + std::to_string(run.links) +
            ",\"points\":" + std::to_string(run.points) + ",\"t\":";
    appendList(data, run.t, 0, run.t.size());
    const std::size_t perFrame = 2 * static_cast<std::size_t>(run.links * run.points);
    data += ",\"xy\":[";
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      if (k) data += ',';
      appendList(data, run.xy, k * perFrame, perFrame);
    }
    data += "],\"tip_deflection\":[";
    for (std::size_t k = 0; k < run.t.size(); ++k) {
      if (k) data += ',';
      appendList(data, run.tipDeflection, k * static_cast<std::size_t>(run.links),
                 static_cast<std::size_t>(run.links));
    }
    data += "]}";
  }
  data += "]}";
  std::string page = kPage;
  page.replace(page.find("@DATA@"), 6, data);
  return page;
}

}  // namespace flexlink::tools
