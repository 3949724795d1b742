// Files written by the CLI, safely: outputs opened before a run and replaced atomically,
// temporaries removed on every exit path (signals included), gnuplot run without a shell.
#pragma once

#include <fstream>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "flexlink/core/exception.hpp"

namespace flexlink::tools {

/// Installs the SIGINT / SIGTERM handlers. During setup (reading and building, until endSetup())
/// a signal removes the registered temporaries and exits with 128 + sig at once. After it the
/// first signal sets interrupted(), which the runs poll to stop cleanly (their output so far
/// kept); a second one removes the registered temporaries and exits with 128 + sig.
void installInterruptHandlers();
/// The run starts: from now on a first signal stops it cleanly (interrupted()).
void endSetup() noexcept;
/// True once SIGINT or SIGTERM arrived; interruptSignal() is its number (0 if none).
bool interrupted() noexcept;
int interruptSignal() noexcept;

/// A run stopped by SIGINT / SIGTERM (exit code 128 + signal).
class Interrupted : public Error {
 public:
  using Error::Error;
};

/// Throws Interrupted if a signal arrived.
void throwIfInterrupted();

/// A path removed by the destructor, or by the signal handler on a second signal.
class TemporaryPath {
 public:
  TemporaryPath() = default;
  explicit TemporaryPath(std::string path);
  TemporaryPath(const TemporaryPath&) = delete;
  TemporaryPath& operator=(const TemporaryPath&) = delete;
  ~TemporaryPath();
  const std::string& path() const noexcept { return path_; }
  /// Forgets the path (it was renamed into place).
  void release() noexcept;

 private:
  std::string path_;
  int slot_ = -1;
};

/// A private directory (mode 0700, under $TMPDIR or /tmp) removed with its contents on every
/// exit path: the place for gnuplot's script, data and image.
class PrivateDirectory {
 public:
  PrivateDirectory();
  ~PrivateDirectory();
  PrivateDirectory(const PrivateDirectory&) = delete;
  PrivateDirectory& operator=(const PrivateDirectory&) = delete;
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
  int slot_ = -1;
};

/// An output the user named, opened before the run so that an unwritable place is an input
/// error (exit 2) and no run is wasted:
/// - "-": standard output;
/// - a regular file (or a symlink to one): written into a temporary beside it and renamed over
///   it by commit(), keeping its permission bits; nothing changes if commit() is never called;
/// - a new path: the same, with mode 0666 & ~umask;
/// - a FIFO or character device: written in place (never replaced by a regular file);
/// - a directory, socket or block device, or the same file as one of `inputs`: refused.
class OutputFile {
 public:
  /// `option` names the command-line option for messages (e.g. "-o").
  OutputFile(const std::string& path, const std::vector<std::string>& inputs,
             const std::string& option);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  std::ostream& stream() noexcept { return *stream_; }
  /// Flushes, checks for write errors and moves the file into place.
  void commit();
  const std::string& path() const noexcept { return path_; }
  bool toStdout() const noexcept { return path_ == "-"; }

 private:
  std::string path_, target_;
  std::unique_ptr<TemporaryPath> temporary_;
  std::ofstream file_;
  std::ostream* stream_ = nullptr;
  bool committed_ = false;
};

/// `text` as a gnuplot single-quoted string: quotes doubled, control characters replaced by
/// spaces (single-quoted strings undergo no backquote or macro substitution).
std::string gnuplotString(const std::string& text);

/// One panel of a figure: curves `y columns` against column `x` of a CSV data file.
struct Panel {
  std::string title, xlabel, ylabel;
  int xColumn = 1;
  std::vector<int> yColumns;  // 1-based CSV columns
  std::vector<std::string> labels;
  bool equalAxes = false;
  std::vector<int> xColumns{};        ///< one per curve (empty: xColumn for every curve)
  std::vector<std::string> styles{};  ///< per curve, gnuplot's `with` (empty: lines lw 1.5)
  std::vector<double> range{};        ///< xmin, xmax, ymin, ymax (empty: gnuplot's choice)
};

/// Renders panels of `csv` (with a header row) with gnuplot (run directly, no shell; script,
/// image and messages in a private directory) and writes the image to `output` (.png or .svg).
void plotPanels(const std::string& csv, const std::vector<Panel>& panels, const std::string& title,
                OutputFile& output, int columns);

/// Throws InputError unless `path` ends in .png or .svg.
void requirePlotExtension(const std::string& path);

}  // namespace flexlink::tools
