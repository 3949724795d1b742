#include "output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "flexlink/io/arm_file.hpp"

extern char** environ;

namespace flexlink::tools {
namespace {

// Paths the signal handler removes on a second signal. Fixed storage: the handler may only
// call async-signal-safe functions (unlink, rmdir, _exit).
constexpr int kSlots = 32;
constexpr std::size_t kPathMax = 4096;
char slotPath[kSlots][kPathMax];
volatile std::sig_atomic_t slotKind[kSlots];  // 0 free, 1 file, 2 directory
volatile std::sig_atomic_t signalSeen = 0;
volatile std::sig_atomic_t inSetup = 1;  // nothing polls yet: a signal ends the process at once

void removeRegistered() noexcept {
  for (int k = 0; k < kSlots; ++k) {
    if (slotKind[k] == 1) ::unlink(slotPath[k]);
  }
  for (int k = 0; k < kSlots; ++k) {
    if (slotKind[k] == 2) ::rmdir(slotPath[k]);
  }
}

extern "C" void onSignal(int number) {
  if (inSetup != 0) {
    static const char message[] = "flexlink: interrupted during setup\n";
    removeRegistered();
    [[maybe_unused]] const ssize_t ignored = ::write(2, message, sizeof message - 1);
    ::_exit(128 + number);
  }
  if (signalSeen != 0) {
    removeRegistered();
    ::_exit(128 + number);
  }
  signalSeen = number;
}

int registerPath(const std::string& path, int kind) {
  if (path.size() >= kPathMax) return -1;
  for (int k = 0; k < kSlots; ++k) {
    if (slotKind[k] == 0) {
      std::memcpy(slotPath[k], path.c_str(), path.size() + 1);
      slotKind[k] = kind;
      return k;
    }
  }
  return -1;  // not covered by the second-signal cleanup; the destructor still removes it
}

void unregisterPath(int slot) noexcept {
  if (slot >= 0) slotKind[slot] = 0;
}

std::string systemMessage() { return std::strerror(errno); }

std::string directoryOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

void installInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

void endSetup() noexcept { inSetup = 0; }

bool interrupted() noexcept { return signalSeen != 0; }
int interruptSignal() noexcept { return static_cast<int>(signalSeen); }

void throwIfInterrupted() {
  if (interrupted()) {
    throw Interrupted(std::string("interrupted by ") +
                      (interruptSignal() == SIGINT ? "SIGINT" : "SIGTERM"));
  }
}

TemporaryPath::TemporaryPath(std::string path) : path_(std::move(path)) {
  slot_ = registerPath(path_, 1);
}

TemporaryPath::~TemporaryPath() {
  if (!path_.empty()) ::unlink(path_.c_str());
  unregisterPath(slot_);
}

void TemporaryPath::release() noexcept {
  unregisterPath(slot_);
  slot_ = -1;
  path_.clear();
}

PrivateDirectory::PrivateDirectory() {
  const char* base = std::getenv("TMPDIR");
  std::string pattern = std::string(base && *base ? base : "/tmp") + "/flexlink.XXXXXX";
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (!::mkdtemp(buffer.data()))
    throw Error("cannot create a temporary directory in " + directoryOf(pattern) + ": " +
                systemMessage());
  path_ = buffer.data();
  slot_ = registerPath(path_, 2);
}

PrivateDirectory::~PrivateDirectory() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
  unregisterPath(slot_);
}

OutputFile::OutputFile(const std::string& path, const std::vector<std::string>& inputs,
                       const std::string& option)
    : path_(path) {
  if (path == "-") {
    stream_ = &std::cout;
    return;
  }
  if (path.empty()) throw InputError(option + ": empty file name");
  struct stat target {};
  const bool exists = ::stat(path.c_str(), &target) == 0;
  if (exists) {
    for (const std::string& input : inputs) {
      struct stat in {};
      if (::stat(input.c_str(), &in) == 0 && in.st_dev == target.st_dev &&
          in.st_ino == target.st_ino) {
        throw InputError(option + " " + path + ": is the input file " + input +
                         "; refusing to overwrite it");
      }
    }
  }
  mode_t mode = 0;
  if (exists) {
    if (S_ISDIR(target.st_mode)) throw InputError(option + " " + path + ": is a directory");
    if (S_ISFIFO(target.st_mode) || S_ISCHR(target.st_mode)) {
      file_.open(path, std::ios::out | std::ios::binary);  // in place: never replaced
      if (!file_) throw InputError(option + " " + path + ": cannot open for writing");
      stream_ = &file_;
      target_ = path;
      return;
    }
    if (!S_ISREG(target.st_mode)) {
      throw InputError(option + " " + path +
                       ": exists and is not a regular file, FIFO or character device");
    }
    // Replace the file a symlink points to, not the link.
    std::error_code error;
    target_ = std::filesystem::canonical(path, error).string();
    if (error) throw InputError(option + " " + path + ": " + error.message());
    mode = target.st_mode & 07777;
  } else {
    struct stat link {};
    if (::lstat(path.c_str(), &link) == 0)
      throw InputError(option + " " + path + ": is a symbolic link to a missing file");
    target_ = path;
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  const std::string directory = directoryOf(target_);
  std::string pattern =
      directory + "/." + std::filesystem::path(target_).filename().string() + ".tmpXXXXXX";
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  const int fd = ::mkstemp(buffer.data());
  if (fd < 0)
    throw InputError(option + " " + path + ": cannot write in " + directory + ": " +
                     systemMessage());
  temporary_ = std::make_unique<TemporaryPath>(buffer.data());
  ::fchmod(fd, mode);
  if (exists && ::geteuid() == 0) {
    [[maybe_unused]] const int ignored = ::fchown(fd, target.st_uid, target.st_gid);
  }
  ::close(fd);
  file_.open(temporary_->path(), std::ios::out | std::ios::trunc | std::ios::binary);
  if (!file_) throw InputError(option + " " + path + ": cannot write in " + directory);
  stream_ = &file_;
}

OutputFile::~OutputFile() {
  if (file_.is_open()) file_.close();
}

void OutputFile::commit() {
  if (committed_) return;
  stream_->flush();
  if (!*stream_) throw Error("writing " + path_ + " failed");
  if (temporary_) {
    file_.close();
    if (!file_) throw Error("writing " + path_ + " failed");
    if (std::rename(temporary_->path().c_str(), target_.c_str()) != 0)
      throw Error("cannot move the output into place at " + path_ + ": " + systemMessage());
    temporary_->release();
  }
  committed_ = true;
}

std::string gnuplotString(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      out += ' ';
    } else if (c == '\'') {
      out += "''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

void requirePlotExtension(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".png" && ext != ".svg")
    throw InputError("--plot " + path + ": the file must end in .png or .svg");
}

void plotPanels(const std::string& csv, const std::vector<Panel>& panels, const std::string& title,
                OutputFile& output, int columns) {
  const std::string ext = std::filesystem::path(output.path()).extension().string();
  const int rows = static_cast<int>((panels.size() + columns - 1) / columns);
  const std::string size = std::to_string(560 * columns) + "," + std::to_string(380 * rows + 40);
  std::string terminal;
  if (ext == ".png") {
    terminal = "pngcairo size " + size + " font 'sans,10'";
  } else if (ext == ".svg") {
    terminal = "svg size " + size + " dynamic font 'sans,10'";
  } else {
    throw InputError(output.path() + ": plot files must end in .png or .svg");
  }
  PrivateDirectory directory;
  const TemporaryPath script(directory.file("plot.gp")), image(directory.file("plot" + ext)),
      log(directory.file("gnuplot.log"));
  {
    std::ofstream gp(script.path());
    gp << "set terminal " << terminal << "\n";
    gp << "set output " << gnuplotString(image.path()) << "\n";
    gp << "set termoption noenhanced\n";
    gp << "set datafile separator ','\n";
    gp << "set key top right box opaque\nset grid\n";
    gp << "set multiplot layout " << rows << "," << columns << " title " << gnuplotString(title)
       << "\n";
    for (const Panel& p : panels) {
      gp << "set title " << gnuplotString(p.title) << "\nset xlabel " << gnuplotString(p.xlabel)
         << "\nset ylabel " << gnuplotString(p.ylabel) << "\n";
      gp << (p.equalAxes ? "set size ratio -1\n" : "set size noratio\n");
      if (p.range.size() == 4) {
        gp.precision(17);
        gp << "set xrange [" << p.range[0] << ":" << p.range[1] << "]\nset yrange [" << p.range[2]
           << ":" << p.range[3] << "]\n";
      } else {
        gp << "set autoscale xy\n";
      }
      gp << "plot ";
      for (std::size_t k = 0; k < p.yColumns.size(); ++k) {
        gp << (k ? ", " : "") << gnuplotString(csv) << " every ::1 using "
           << (p.xColumns.empty() ? p.xColumn : p.xColumns[k]) << ":" << p.yColumns[k] << " with "
           << (p.styles.empty() ? std::string("lines lw 1.5") : p.styles[k]) << " title "
           << gnuplotString(p.labels[k]);
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
    if (!gp.flush()) throw Error("cannot write the gnuplot script");
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.path().c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0600);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::string program = "gnuplot", scriptArgument = script.path();
  char* argv[] = {program.data(), scriptArgument.data(), nullptr};
  pid_t child = 0;
  const int spawned = posix_spawnp(&child, "gnuplot", &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) {
    throw Error("cannot run gnuplot to draw " + output.path() +
                " (is gnuplot installed? Debian: gnuplot-nox): " + std::strerror(spawned));
  }
  int status = 0;
  while (true) {
    const pid_t done = ::waitpid(child, &status, WNOHANG);
    if (done == child) break;
    if (done < 0 && errno != EINTR) throw Error("waiting for gnuplot failed: " + systemMessage());
    if (interrupted()) {
      ::kill(child, SIGTERM);
      ::waitpid(child, &status, 0);
      throwIfInterrupted();
    }
    ::usleep(2000);
  }
  struct stat drawn {};
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || ::stat(image.path().c_str(), &drawn) != 0 ||
      drawn.st_size == 0) {
    std::ifstream messages(log.path());
    std::string text((std::istreambuf_iterator<char>(messages)), std::istreambuf_iterator<char>());
    throw Error("gnuplot failed to draw " + output.path() + ": " + text);
  }
  std::ifstream in(image.path(), std::ios::binary);
  output.stream() << in.rdbuf();
  output.commit();
}

}  // namespace flexlink::tools
