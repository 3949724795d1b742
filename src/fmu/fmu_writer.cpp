// Writes the FMU of an arm file (fmu_writer.hpp).
#include "fmu_writer.hpp"

#include <zip.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>

#include "flexlink/arm/conditioning.hpp"
#include "flexlink/flexlink.hpp"
#include "flexlink/version.hpp"
#include "model_description.hpp"

namespace flexlink::fmu {

namespace {

namespace fs = std::filesystem;

/// A GUID from the FMU's content (the same inputs give the same GUID).
std::string guidOf(const std::string& content) {
  const std::size_t a = std::hash<std::string>{}(content);
  const std::size_t b = std::hash<std::string>{}(content + kVersion);
  char text[48];
  std::snprintf(text, sizeof text, "{%08x-%04x-%04x-%04x-%012llx}", static_cast<unsigned>(a >> 32),
                static_cast<unsigned>((a >> 16) & 0xffff), static_cast<unsigned>(a & 0xffff),
                static_cast<unsigned>(b >> 48),
                static_cast<unsigned long long>(b & 0xffffffffffffULL));
  return text;
}

/// The zip archive being written; discarded (nothing left) unless close() succeeded.
class Archive {
 public:
  explicit Archive(const std::string& path) {
    int error = 0;
    zip_ = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
    if (!zip_) throw Error("cannot create the FMU archive " + path);
  }
  ~Archive() {
    if (zip_) zip_discard(zip_);
  }
  Archive(const Archive&) = delete;
  Archive& operator=(const Archive&) = delete;

  void addText(const std::string& name, std::string text) {
    texts_.push_back(std::move(text));  // (zip_source_buffer reads it at zip_close)
    add(name, zip_source_buffer(zip_, texts_.back().data(), texts_.back().size(), 0));
  }
  void addFile(const std::string& name, const std::string& path) {
    add(name, zip_source_file(zip_, path.c_str(), 0, -1));
  }
  void close() {
    if (zip_close(zip_) != 0)
      throw Error(std::string("cannot write the FMU: ") + zip_strerror(zip_));
    zip_ = nullptr;
  }

 private:
  void add(const std::string& name, zip_source_t* source) {
    if (!source || zip_file_add(zip_, name.c_str(), source, ZIP_FL_ENC_UTF_8) < 0) {
      if (source) zip_source_free(source);
      throw Error("cannot add " + name + " to the FMU: " + zip_strerror(zip_));
    }
  }

  zip_t* zip_ = nullptr;
  std::vector<std::string> texts_;
};

}  // namespace

std::string fmuBinary() {
  if (const char* env = std::getenv("FLEXLINK_FMU_BINARY"); env && *env) return env;
  for (const char* candidate : {FLEXLINK_FMU_BUILD_BINARY, FLEXLINK_FMU_INSTALLED_BINARY}) {
    std::error_code e;
    if (fs::is_regular_file(candidate, e)) return candidate;
  }
  throw Error("the FMU binary (flexlink_fmu.so) is neither at " +
              std::string(FLEXLINK_FMU_INSTALLED_BINARY) + " nor at " + FLEXLINK_FMU_BUILD_BINARY +
              " (set FLEXLINK_FMU_BINARY)");
}

std::string identifierOf(const std::string& fmuPath) {
  std::string id;
  for (const char c : fs::path(fmuPath).stem().string())
    id += (std::isalnum(static_cast<unsigned char>(c)) || c == '_') ? c : '_';
  if (id.empty() || std::isdigit(static_cast<unsigned char>(id[0]))) id = "arm_" + id;
  return id.substr(0, 64);
}

Written writeFmu(const tools::ArmFile& file, const std::vector<tools::Override>& overrides,
                 const std::string& modelIdentifier, const std::string& binary,
                 const std::string& zipPath) {
  // the tables the arm file reads travel with it, below resources/
  const fs::path armDirectory = fs::absolute(file.path).parent_path();
  std::vector<std::pair<std::string, std::string>> tables;  // (name in resources/, path)
  for (std::size_t k = 1; k < file.inputs.size(); ++k) {
    const fs::path relative = fs::absolute(file.inputs[k]).lexically_relative(armDirectory);
    if (relative.empty() || *relative.begin() == "..")
      throw tools::InputError(file.path +
                              ": an FMU carries the tables below the arm file's folder only, "
                              "not " +
                              file.inputs[k]);
    tables.emplace_back(relative.generic_string(), file.inputs[k]);
  }
  ArmParameters p = file.arm;
  if (!file.scenarios.empty()) p.damping = file.scenario("").damping;
  const DynamicArm arm(p);
  requireWellConditioned(arm);
  std::vector<std::string> names;
  if (file.elasticJoints()) {
    const ElasticJointArm<DynamicArm> elastic(p);
    for (int k = 0; k < elastic.coordinates(); ++k) names.push_back(coordinateName(elastic, k));
  } else {
    for (int k = 0; k < arm.coordinates(); ++k) names.push_back(coordinateName(arm, k));
  }
  const Layout layout = makeLayout(arm.links(), names);
  std::string overridesText;  // (one per line: resources/overrides.txt)
  for (const tools::Override& o : overrides) {
    if (o.key.find_first_of("\r\n") != std::string::npos ||
        o.value.find_first_of("\r\n") != std::string::npos)
      throw tools::InputError("override " + o.key.substr(0, 64) +
                              ": an FMU carries overrides of one line; write the value in YAML's "
                              "flow style ([a, b], {k: v})");
    overridesText += o.key + "=" + o.value + "\n";
  }
  Description d;
  d.modelName = file.name.empty() ? modelIdentifier : file.name;
  d.modelIdentifier = modelIdentifier;
  d.guid = guidOf(file.text + "\n" + overridesText);
  d.description = "flexlink " + std::string(kVersion) + ": " + modelName(arm.model()) +
                  " model of a planar flexible arm, " + std::to_string(arm.links()) + " links, " +
                  std::to_string(arm.coordinates()) + " coordinates";
  d.generationTool = "flexlink " + std::string(kVersion);
  if (!file.scenarios.empty()) {
    const tools::Scenario& s = file.scenario("");
    d.stopTime = s.duration;
    d.stepSize = s.outputStep;
  }
  Archive archive(zipPath);
  archive.addText("modelDescription.xml", modelDescription(layout, d));
  archive.addFile("binaries/linux64/" + modelIdentifier + ".so", binary);
  archive.addFile(std::string("binaries/linux64/") + FLEXLINK_FMU_CARRIED_SONAME,
                  FLEXLINK_FMU_CARRIED_FILE);  // (yaml-cpp, found through RUNPATH $ORIGIN)
  archive.addText("resources/arm.yaml", file.text);
  archive.addText("resources/overrides.txt", overridesText);
  archive.addText("resources/guid.txt", d.guid + "\n");
  for (const auto& [name, path] : tables) archive.addFile("resources/" + name, path);
  archive.close();
  return {modelIdentifier, d.guid, 2 * arm.coordinates(), arm.links()};
}

}  // namespace flexlink::fmu
