// Sweep files (sweep.hpp): reading, the cases' overrides, the table's text. Free of the
// runner, so that the fuzzer and the tests link it alone.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "nearest_name.hpp"
#include "sweep.hpp"
#include "yaml_document.hpp"

namespace flexlink::tools {
namespace {

[[noreturn]] void fail(const std::string& path, const YAML::Node& at, const std::string& key,
                       const std::string& message) {
  std::string where = path;
  if (at.IsDefined() && at.Mark().line >= 0)
    where += ":" + std::to_string(at.Mark().line + 1) + ":" + std::to_string(at.Mark().column + 1);
  throw InputError(where + ": " + key + ": " + message);
}

/// A YAML value as one line of flow-style text (what an override's value is), at most
/// FileLimits::maxValueBytes long, as a --set value.
std::string flowText(const std::string& path, const YAML::Node& node, const std::string& key) {
  YAML::Emitter out;
  out.SetMapFormat(YAML::Flow);
  out.SetSeqFormat(YAML::Flow);
  out << node;
  if (out.size() > FileLimits::maxValueBytes)
    fail(path, node, key,
         "the value is longer than " + std::to_string(FileLimits::maxValueBytes) +
             " characters as an override (docs/cli.md: limits of arm files)");
  return out.c_str();
}

void appendNumber(std::string& out, double value) {
  if (std::isnan(value)) {
    out += "nan";
    return;
  }
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

/// RFC 4180: quoted if it holds a comma, quote or line break.
void appendText(std::string& out, const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) {
    out += text;
    return;
  }
  out += '"';
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
}

/// The overrides of a map of key -> value (a run, or the grid), keys in file order.
std::vector<std::pair<std::string, YAML::Node>> entries(const std::string& path,
                                                        const YAML::Node& map,
                                                        const std::string& key) {
  if (!map.IsMap()) fail(path, map, key, "expected a mapping of key paths to values");
  std::vector<std::pair<std::string, YAML::Node>> out;
  std::set<std::string> seen;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) fail(path, kv.first, key, "expected a key path, got a collection");
    const std::string name = kv.first.Scalar();
    if (name.empty() || name.find('=') != std::string::npos)
      fail(path, kv.first, key, "expected a key path such as links[0].modes, got '" + name + "'");
    if (!seen.insert(name).second) fail(path, kv.first, key + "." + name, "duplicate key");
    out.emplace_back(name, kv.second);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& sweepOutputNames() {
  static const std::vector<std::string> names = {
      "peak_tip_deflection", "settling_time", "final_theta", "final_tip",
      "energy_change",       "end_time",      "steps",       "frequencies",
      "link_frequencies",    "wall_seconds"};
  return names;
}

std::size_t SweepSpec::cases() const {
  std::size_t count = runs.size();
  for (const auto& v : gridValues) count *= v.size();
  return count;
}

std::vector<Override> SweepSpec::overrides(std::size_t index) const {
  std::size_t gridPoints = 1;
  for (const auto& v : gridValues) gridPoints *= v.size();
  std::vector<Override> out = base;
  const auto& run = runs.at(index / gridPoints);
  out.insert(out.end(), run.begin(), run.end());
  std::size_t rest = index % gridPoints;
  // the last grid key varies fastest
  std::vector<Override> grid(gridKeys.size());
  for (std::size_t k = gridKeys.size(); k-- > 0;) {
    const std::size_t size = gridValues[k].size();
    grid[k] = {gridKeys[k], gridValues[k][rest % size]};
    rest /= size;
  }
  out.insert(out.end(), grid.begin(), grid.end());
  return out;
}

bool SweepSpec::simulates() const {
  for (const auto& o : outputs)
    if (o != "frequencies" && o != "link_frequencies") return true;
  return false;
}

SweepSpec readSweepFile(const std::string& path) {
  return readSweepText(readBoundedFile(path, "a sweep file"), path);
}

SweepSpec readSweepText(const std::string& text, const std::string& path) {
  // (one document, UTF-8, as an arm file: a second document was read without a word)
  const YAML::Node root = loadSingleDocument(text, path, "a sweep file");
  if (!root.IsMap())
    throw InputError(path +
                     ":1:1: expected a mapping with grid: and/or runs: (docs/cli.md: Sweeps)");
  SweepSpec spec;
  spec.path = path;
  std::set<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : "";
    if (key != "scenario" && key != "grid" && key != "runs" && key != "outputs")
      fail(path, kv.first, key,
           "unknown key" +
               didYouMean(key, std::vector<std::string>{"grid", "outputs", "runs", "scenario"}) +
               " (expected one of: grid, outputs, runs, scenario)");
    if (!seen.insert(key).second) fail(path, kv.first, key, "duplicate key");
  }
  if (const YAML::Node s = root["scenario"]) {
    if (!s.IsScalar()) fail(path, s, "scenario", "expected a scenario name");
    spec.scenario = s.Scalar();
  }
  std::vector<std::string> runKeys;
  if (const YAML::Node runs = root["runs"]) {
    if (!runs.IsSequence() || runs.size() == 0)
      fail(path, runs, "runs", "expected a non-empty list of maps of overrides");
    if (runs.size() > SweepLimits::maxCases)
      fail(path, runs, "runs", "more than " + std::to_string(SweepLimits::maxCases) + " runs");
    for (std::size_t i = 0; i < runs.size(); ++i) {
      std::vector<Override> run;
      for (const auto& [name, value] : entries(path, runs[i], "runs[" + std::to_string(i) + "]")) {
        run.push_back({name, flowText(path, value, "runs[" + std::to_string(i) + "]." + name)});
        bool known = false;
        for (const auto& k : runKeys) known = known || k == name;
        if (!known) runKeys.push_back(name);
      }
      spec.runs.push_back(run);
    }
  } else {
    spec.runs.emplace_back();
  }
  if (const YAML::Node grid = root["grid"]) {
    for (const auto& [name, values] : entries(path, grid, "grid")) {
      if (!values.IsSequence() || values.size() == 0)
        fail(path, values, "grid." + name, "expected a non-empty list of values");
      if (values.size() > SweepLimits::maxValues)
        fail(path, values, "grid." + name,
             "more than " + std::to_string(SweepLimits::maxValues) + " values");
      for (const auto& k : runKeys)
        if (k == name) fail(path, values, "grid." + name, "also set by runs");
      spec.gridKeys.push_back(name);
      std::vector<std::string> texts;
      for (const auto& v : values) texts.push_back(flowText(path, v, "grid." + name));
      spec.gridValues.push_back(texts);
    }
  }
  if (!root["grid"] && !root["runs"])
    throw InputError(path + ":1:1: a sweep needs grid: or runs: (docs/cli.md: Sweeps)");
  spec.keys = runKeys;
  spec.keys.insert(spec.keys.end(), spec.gridKeys.begin(), spec.gridKeys.end());
  if (spec.keys.size() > SweepLimits::maxKeys)
    throw InputError(path + ": more than " + std::to_string(SweepLimits::maxKeys) + " keys");
  double count = static_cast<double>(spec.runs.size());
  for (const auto& v : spec.gridValues) count *= static_cast<double>(v.size());
  if (count > static_cast<double>(SweepLimits::maxCases))
    throw InputError(path + ": the sweep has " + formatLimit(count) + " cases, more than " +
                     std::to_string(SweepLimits::maxCases));
  if (const YAML::Node outputs = root["outputs"]) {
    if (!outputs.IsSequence() || outputs.size() == 0)
      fail(path, outputs, "outputs", "expected a non-empty list of output names");
    const auto& names = sweepOutputNames();
    std::set<std::string> wanted;
    for (const auto& o : outputs) {
      std::string list;
      for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
      if (!o.IsScalar() || std::find(names.begin(), names.end(), o.Scalar()) == names.end())
        fail(path, o, "outputs",
             "unknown output" + (o.IsScalar() ? didYouMean(o.Scalar(), names) : "") +
                 " (expected one of: " + list + ")");
      if (!wanted.insert(o.Scalar()).second) fail(path, o, "outputs", "listed twice");
    }
    for (const auto& n : names)  // table order, whatever the file's order
      if (wanted.count(n)) spec.outputs.push_back(n);
  } else {
    spec.outputs = sweepOutputNames();
    spec.outputs.pop_back();  // wall_seconds: not reproducible, only on request
  }
  return spec;
}

std::vector<std::string> sweepColumns(const SweepSpec& spec, int links) {
  std::vector<std::string> columns;
  for (const auto& o : spec.outputs) {
    if (o == "final_theta") {
      for (int i = 1; i <= links; ++i) columns.push_back("final_theta" + std::to_string(i));
    } else if (o == "final_tip") {
      columns.insert(columns.end(), {"final_tip_x", "final_tip_y"});
    } else if (o == "frequencies") {
      columns.insert(columns.end(), {"f1_hz", "f2_hz", "f3_hz"});
    } else if (o == "link_frequencies") {
      for (int i = 1; i <= links; ++i) columns.push_back("link" + std::to_string(i) + "_f1_hz");
    } else {
      columns.push_back(o);
    }
  }
  return columns;
}

std::string sweepCsvHeader(const SweepSpec& spec, int links) {
  std::string out = "index";
  for (const auto& k : spec.keys) appendText(out += ',', k);
  out += ",status";
  for (const auto& c : sweepColumns(spec, links)) out += "," + c;
  out += ",message\n";
  return out;
}

std::string sweepCsvRow(const SweepRow& row) {
  std::string out = std::to_string(row.index);
  for (const auto& v : row.values) appendText(out += ',', v);
  appendText(out += ',', row.status);
  for (double r : row.results) appendNumber(out += ',', r);
  appendText(out += ',', row.message);
  out += '\n';
  return out;
}

std::pair<std::size_t, std::size_t> shardRange(std::size_t count, std::size_t shard,
                                               std::size_t shards) {
  return {count * shard / shards, count * (shard + 1) / shards};
}

}  // namespace flexlink::tools
