// Helpers of the CLI tests: a file's contents and a per-process scratch directory.
#pragma once

#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>

namespace flexlink::test {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A new empty directory $TMPDIR/<prefix>XXXXXX (mkdtemp: never one that exists), made on first
/// use and removed with its contents when the process exits.
inline const std::filesystem::path& scratchDirectory(const std::string& prefix) {
  struct Scratch {
    std::filesystem::path path;
    explicit Scratch(const std::string& prefix) {
      std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "XXXXXX")).string();
      if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed: " + pattern);
      path = pattern;
    }
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Scratch dir(prefix);
  return dir.path;
}

}  // namespace flexlink::test
