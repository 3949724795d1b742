// The CLI under hostile input, as a user would hit it: no command injection through names or
// paths, no destroyed files, exit 2 with a location for every bad input, bounded resources,
// no silent NaN, clean interrupts. The CLI runs without a shell (posix_spawn), so the test
// itself passes hostile paths through unchanged.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "cli_support.hpp"
#include "flexlink/io/arm_file.hpp"

extern char** environ;

namespace fs = std::filesystem;

namespace {

struct Run {
  int status;
  std::string out, err;
  double seconds;
  long maxResidentKb;
};

using flexlink::test::slurp;
const fs::path& scratch() { return flexlink::test::scratchDirectory("flexlink_safety_"); }

/// Runs the CLI with `arguments` (no shell); optionally sends `signal` once `ready()` holds
/// (polled every 10 ms, at most 120 s). `environment` entries (NAME=value) are added.
Run run(const std::vector<std::string>& arguments, int signal = 0,
        const std::function<bool()>& ready = {}, const std::vector<std::string>& environment = {}) {
  const fs::path out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  std::vector<std::string> words = {FLEXLINK_CLI};
  words.insert(words.end(), arguments.begin(), arguments.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::vector<std::string> env(
      environ, environ + [] {
        int k = 0;
        while (environ[k]) ++k;
        return k;
      }());
  env.insert(env.end(), environment.begin(), environment.end());
  std::vector<char*> envp;
  for (auto& e : env) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t child = 0;
  const auto start = std::chrono::steady_clock::now();
  REQUIRE(posix_spawn(&child, FLEXLINK_CLI, &actions, nullptr, argv.data(), envp.data()) == 0);
  posix_spawn_file_actions_destroy(&actions);
  if (signal != 0) {
    for (int k = 0; k < 12000 && !ready(); ++k)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ::kill(child, signal);
  }
  int raw = 0;
  struct rusage usage {};
  ::wait4(child, &raw, 0, &usage);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -WTERMSIG(raw), slurp(out), slurp(err), seconds,
          usage.ru_maxrss};
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

const std::string kPaper = std::string(FLEXLINK_EXAMPLES) + "/de_luca_siciliano_1991.yaml";

const std::string kOneLink = R"(name: one link
links:
  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, hub_inertia: 0.1}
payload: {mass: 0.1, inertia: 0.0005}
scenarios:
  short:
    torque: {type: constant, value: [0.1]}
    duration: 0.2
    output_step: 0.01
)";

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// No temporary of ours left anywhere under `dir`.
bool noTemporaries(const fs::path& dir) {
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (contains(name, ".tmp") || contains(name, "flexlink.") || contains(name, ".data.csv"))
      return false;
  }
  return true;
}

/// Exit 2, one message that starts with FILE:LINE:COL and names `parts`, within `seconds`;
/// for `simulate`, an existing -o file and a new --plot file are left as they were.
void expectLocatedError(const std::string& name, const std::string& yaml,
                        const std::vector<std::string>& parts,
                        const std::vector<std::string>& extra = {"modes"}, double seconds = 10) {
  const fs::path file = write(name + ".yaml", yaml);
  std::vector<std::string> args = {extra.front(), file.string()};
  args.insert(args.end(), extra.begin() + 1, extra.end());
  const fs::path output = write(name + ".csv", "previous contents\n");
  const fs::path plot = scratch() / (name + ".png");
  if (extra.front() == "simulate") {
    for (const std::string& a :
         {std::string("-o"), output.string(), std::string("--plot"), plot.string()})
      args.push_back(a);
  }
  const Run r = run(args);
  CHECK(slurp(output) == "previous contents\n");
  CHECK_FALSE(fs::exists(plot));
  CHECK(noTemporaries(scratch()));
  INFO(name << ": " << r.err);
  CHECK(r.status == 2);
  CHECK(r.err.rfind("flexlink: error: " + file.string() + ":", 0) == 0);
  const std::string after = r.err.substr(std::min(r.err.size(), 17 + file.string().size() + 1));
  CHECK(std::isdigit(static_cast<unsigned char>(after.empty() ? 'x' : after[0])));  // LINE
  CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  for (const auto& p : parts) CHECK(contains(r.err, p));
  CHECK(r.seconds < seconds);
}

}  // namespace

TEST_CASE("no command runs through names, scenario names or plot paths", "[cli][safety]") {
  const fs::path marker = scratch() / "pwned";
  const std::string payload =
      "x'\nsystem('touch " + marker.string() + "')\n#`touch " + marker.string() + "`";
  std::string yaml = kOneLink;
  yaml.replace(
      yaml.find("name: one link"), 14, "name: \"" + [&] {
        std::string escaped;
        for (char c : payload) escaped += c == '\n' ? std::string("\\n") : std::string(1, c);
        return escaped;
      }() + "\"");
  yaml.replace(yaml.find("short:"), 6, "\"s'\\nsystem('touch " + marker.string() + "')\":");
  const fs::path arm = write("hostile.yaml", yaml);
  const Run modes = run({"modes", arm.string(), "--plot", (scratch() / "modes.png").string()});
  INFO(modes.err);
  CHECK(modes.status == 0);
  CHECK(fs::file_size(scratch() / "modes.png") > 1000);
  // A plot path that would run commands in a shell string.
  // (names without '/': the shell would have run them in the working directory)
  const fs::path weird = scratch() / "a'; touch pwned2; '$(touch pwned3)`touch pwned4`.png";
  const Run sim = run({"simulate", arm.string(), "--plot", weird.string(), "-o",
                       (scratch() / "hostile.csv").string()});
  INFO(sim.err);
  CHECK(sim.status == 0);
  CHECK(fs::file_size(weird) > 1000);
  CHECK_FALSE(fs::exists(marker));
  for (const char* name : {"pwned2", "pwned3", "pwned4"}) {
    CHECK_FALSE(fs::exists(fs::current_path() / name));
    CHECK_FALSE(fs::exists(scratch() / name));
  }
  fs::remove(weird);
}

TEST_CASE("outputs (-o) never destroy what they should not", "[cli][safety]") {
  const fs::path arm = write("arm.yaml", kOneLink);
  SECTION("the input itself, also through a symlink, is refused before the run") {
    const Run r = run({"simulate", arm.string(), "-o", arm.string()});
    CHECK(r.status == 2);
    CHECK(contains(r.err, "is the input file"));
    fs::create_symlink(arm, scratch() / "link-to-input.csv");
    const Run l = run({"simulate", arm.string(), "-o", (scratch() / "link-to-input.csv").string()});
    CHECK(l.status == 2);
    CHECK(slurp(arm) == kOneLink);
    const Run p = run(
        {"simulate", arm.string(), "--plot", arm.string() + ".png", "-o", arm.string() + ".png"});
    CHECK(p.status == 2);
  }
  SECTION("a symlink stays a symlink; the file it points to is replaced") {
    const fs::path target = write("target.csv", "old\n");
    const fs::path link = scratch() / "out-link.csv";
    fs::create_symlink(target, link);
    const Run r = run({"simulate", arm.string(), "-o", link.string()});
    CHECK(r.status == 0);
    CHECK(fs::is_symlink(link));
    CHECK(slurp(target).rfind("t,theta1", 0) == 0);
  }
  SECTION("a file's mode is kept") {
    const fs::path secret = write("secret.csv", "old\n");
    fs::permissions(secret, fs::perms::owner_read | fs::perms::owner_write);
    REQUIRE(run({"simulate", arm.string(), "-o", secret.string()}).status == 0);
    CHECK((fs::status(secret).permissions() & fs::perms::all) ==
          (fs::perms::owner_read | fs::perms::owner_write));
  }
  SECTION("a FIFO is written into, not replaced") {
    const fs::path fifo = scratch() / "out.fifo";
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    std::string received;
    std::thread reader([&] { received = slurp(fifo); });
    const Run r = run({"simulate", arm.string(), "-o", fifo.string()});
    reader.join();
    CHECK(r.status == 0);
    CHECK(fs::is_fifo(fifo));
    CHECK(received.rfind("t,theta1", 0) == 0);
    CHECK(std::count(received.begin(), received.end(), '\n') == 22);  // header + 21 samples
  }
  SECTION("a character device stays one") {
    const Run r = run({"simulate", arm.string(), "-o", "/dev/null"});
    CHECK(r.status == 0);
    CHECK(fs::is_character_file("/dev/null"));
  }
  SECTION("-o - is standard output") {
    const Run r = run({"simulate", arm.string(), "-o", "-"});
    CHECK(r.status == 0);
    CHECK(r.out.rfind("t,theta1", 0) == 0);
  }
  SECTION("an unwritable place is exit 2 before the run; a directory is refused") {
    const Run r = run({"simulate", arm.string(), "-o", (scratch() / "missing/dir/out.csv").string(),
                       "--duration", "1000", "--output-step", "0.1"});
    CHECK(r.status == 2);
    CHECK(r.seconds < 5);
    CHECK(contains(r.err, "cannot write"));
    CHECK(run({"simulate", arm.string(), "-o", scratch().string()}).status == 2);
  }
  CHECK(noTemporaries(scratch()));
}

TEST_CASE("bad input is exit 2 with FILE:LINE:COL", "[cli][safety]") {
  expectLocatedError("nonscalar_key", "links:\n  - {[length]: 1}\n", {"plain key"});
  expectLocatedError("tiny_length",
                     "links:\n  - {length: 1e-300, density: 0.2, rigidity: 1, modes: 2}\n",
                     {"links[0].length", "1e-300"});
  expectLocatedError("tiny_density",
                     "links:\n  - {length: 0.5, density: 1e-308, rigidity: 1, modes: 2}\n",
                     {"links[0].density"});
  expectLocatedError("huge_length",
                     "links:\n  - {length: 1e300, density: 0.2, rigidity: 1, modes: 2}\n",
                     {"links[0].length"});
  expectLocatedError("not_utf8", "name: caf\xe9\nlinks: []\n", {":1:10:", "UTF-8"},
                     {"modes", "--format", "json"});
  expectLocatedError("empty", "", {":1:1:", "empty"});
  // yaml-cpp's LoadAll never returns on a lone ',' (found by the fuzzer): bounded here.
  expectLocatedError("lone_comma", ",", {":1:1:", "malformed YAML"}, {"modes"}, 5);
  expectLocatedError("comments_only", "# nothing\n", {":1:1:", "empty"});
  const Run dir = run({"modes", scratch().string()});
  CHECK(dir.status == 2);
  CHECK(contains(dir.err, "is a directory"));
  const Run missing = run({"modes", (scratch() / "nope.yaml").string()});
  CHECK(missing.status == 2);
}

TEST_CASE("nonsense that used to pass silently is refused", "[cli][safety]") {
  const std::string link = "links:\n  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1}\n";
  expectLocatedError(
      "duplicate_key",
      "links:\n  - {length: 0.5, length: 0.7, density: 0.2, rigidity: 1, modes: 1}\n",
      {":2:", "links[0].length", "duplicate key"});
  expectLocatedError("duplicate_scenario",
                     link + "scenarios:\n  a: {duration: 1}\n  a: {duration: 2}\n",
                     {":5:", "scenarios.a", "duplicate key"});
  expectLocatedError("two_documents", link + "---\n" + link, {":3:", "second YAML document"});
  expectLocatedError("cvode_output_step_above_duration",
                     link +
                         "scenarios:\n  a: {integrator: {type: cvode}, duration: 0.5, "
                         "output_step: 1.0}\n",
                     {"scenarios.a", "longer than the duration"}, {"simulate"});
  expectLocatedError("cvode_uneven_output_step",
                     link +
                         "scenarios:\n  a: {integrator: {type: cvode}, duration: 1.0, "
                         "output_step: 0.3}\n",
                     {"scenarios.a", "does not divide"}, {"simulate"});
  // A top-level description is documented free text, shown by `modes`.
  const fs::path described = write("described.yaml", "description: a test arm\n" + link);
  const Run r = run({"modes", described.string()});
  CHECK(r.status == 0);
  CHECK(contains(r.out, "a test arm"));
}

TEST_CASE("resources are bounded and checked before any work", "[cli][safety]") {
  std::string many = "links:\n";
  for (int i = 0; i < 2000; ++i) many += "  - {length: 0.5, density: 0.2, rigidity: 1, modes: 0}\n";
  expectLocatedError("many_links", many, {"links", "at most"}, {"modes"}, 5);
  std::string hundred = "links:\n";
  for (int i = 0; i < 100; ++i)
    hundred += "  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1}\n";
  expectLocatedError("hundred_links", hundred, {"at most"}, {"modes"}, 5);
  expectLocatedError("many_modes",
                     "links:\n  - {length: 0.5, density: 0.2, rigidity: 1, modes: 1000}\n",
                     {"links[0].modes", "0..20"}, {"modes"}, 5);
  const fs::path arm = write("bounded.yaml", kOneLink);
  const Run longRun = run({"simulate", arm.string(), "--duration", "1e9"});
  CHECK(longRun.status == 2);
  CHECK(contains(longRun.err, "limit"));
  CHECK(longRun.seconds < 5);
  const Run samples =
      run({"modes", arm.string(), "--plot", (scratch() / "s.png").string(), "--samples", "1e8"});
  CHECK(samples.status == 2);
  CHECK_FALSE(fs::exists(scratch() / "s.png"));
  const Run steps = run({"simulate", arm.string(), "--dt", "0.05"});  // > output_step 0.01
  CHECK(steps.status == 2);
  CHECK(contains(steps.err, "--output-step"));
  const Run fixed = run({"simulate", arm.string(), "--dt", "0.005", "--output-step", "0.02"});
  CHECK(fixed.status == 0);
  CHECK(std::count(fixed.out.begin(), fixed.out.end(), '\n') == 12);  // header + 11 samples
  const Run twice = run({"simulate", arm.string(), "--dt", "0.01", "--dt", "0.02"});
  CHECK(twice.status == 2);
  const Run cvodeSteps =
      run({"simulate", write("steps.yaml", std::string(kOneLink) + "    integrator: {type: cvode, "
                                                                   "max_steps: 5000}\n")
                           .string()});
  CHECK(cvodeSteps.status == 0);
  const Run atol = run({"simulate", arm.string(), "--integrator", "cvode", "--atol", "1e-308"});
  CHECK(atol.status == 2);
  CHECK(contains(atol.err, "--atol"));
  // A CVODE failure is exit 1 with CVODE's flag name (freed: the sanitizer run checks leaks).
  const Run tooMuch =
      run({"simulate",
           write("too_much.yaml", std::string(kOneLink) + "    integrator: {type: cvode, "
                                                          "max_steps: 1}\n")
               .string(),
           "-o", (scratch() / "too_much.csv").string()});
  CHECK(tooMuch.status == 1);
  CHECK(contains(tooMuch.err, "CV_TOO_MUCH_WORK"));
  CHECK(slurp(scratch() / "too_much.csv").rfind("t,theta1", 0) == 0);  // samples up to then
}

TEST_CASE("a long run streams its samples: memory does not grow with the duration",
          "[cli][safety]") {
  const auto resident = [](const std::string& duration) {
    const Run r = run({"simulate", kPaper, "--scenario", "fig9", "--duration", duration, "--dt",
                       "0.002", "--output-step", "0.002", "-o", "/dev/null"});
    REQUIRE(r.status == 0);
    return r.maxResidentKb;
  };
  const long brief = resident("2"), longer = resident("400");  // 1001 vs 200001 samples
  INFO("max resident: " << brief << " kB for 2 s, " << longer << " kB for 400 s");
#ifdef __SANITIZE_ADDRESS__
  // AddressSanitizer's quarantine keeps freed blocks (256 MB by default): no bound to check.
  WARN("AddressSanitizer build: resident size not compared");
#else
  CHECK(longer - brief < 20000);  // held in memory, 200000 samples would take > 60 MB
#endif
}

TEST_CASE("a write error (a full disk) ends the run with exit 1 and the reason", "[cli][safety]") {
  // the rows are written on a second thread: its error must reach the exit status, in CSV and
  // in JSON, however long the run
  for (const char* format : {"csv", "json"}) {
    for (const char* duration : {"0.05", "20"}) {
      const Run r = run({"simulate", kPaper, "--scenario", "fig9", "--duration", duration,
                         "--format", format, "-o", "/dev/full"});
      INFO(format << ", " << duration << " s: " << r.err);
      CHECK(r.status == 1);  // (the error shows in a row's write or, for a short run, at close)
      CHECK((contains(r.err, "writing the output failed") ||
             contains(r.err, "writing /dev/full failed")));
    }
  }
}

TEST_CASE("an arm that validates but is numerically singular is refused with the reason",
          "[cli][safety]") {
  // B(0) is indefinite in double precision: payload inertia 1e12 times rho l^3 of the links.
  const std::string singular =
      "links:\n"
      "  - {length: 0.1, density: 0.001, rigidity: 1, modes: 1}\n"
      "  - {length: 0.1, density: 0.001, rigidity: 1, modes: 1}\n"
      "payload: {mass: 0, inertia: 1000}\n";
  expectLocatedError("singular", singular, {"numerically"});
  expectLocatedError("singular_eval", singular, {"numerically"},
                     {"eval", "--q", "0,0,0,0", "--qd", "0,0,0,0"});
  expectLocatedError("singular_simulate", singular + "scenarios:\n  a: {duration: 0.1}\n",
                     {"numerically"}, {"simulate"});
  // Shapes of a tiny light link bounded by a huge tip inertia: 20 modes no longer orthogonal.
  expectLocatedError("not_orthogonal",
                     "links:\n  - {length: 0.001, density: 0.001, rigidity: 1, modes: 20}\n"
                     "payload: {inertia: 1000}\n",
                     {"numerically"});
}

TEST_CASE("every scenario of every shipped example runs", "[cli][examples]") {
  for (const auto& entry : fs::directory_iterator(FLEXLINK_EXAMPLES)) {
    if (entry.path().extension() != ".yaml") continue;
    const flexlink::tools::ArmFile file = flexlink::tools::readArmFile(entry.path().string());
    for (const auto& scenario : file.scenarios) {
      const Run r =
          run({"simulate", entry.path().string(), "--scenario", scenario.name, "-o", "/dev/null"});
      INFO(entry.path().filename().string() << " " << scenario.name << ": " << r.err);
      CHECK(r.status == 0);
    }
  }
}

TEST_CASE("SIGINT and SIGTERM keep the samples so far and leave no temporaries",
          "[cli][safety][signals]") {
  const fs::path tmp = scratch() / "tmpdir";
  fs::create_directories(tmp);
  const std::vector<std::string> env = {"TMPDIR=" + tmp.string()};
  const fs::path out = scratch() / "interrupted.csv";
  // 1000 s of the paper's arm: tens of seconds of work, stopped after about one.
  const std::vector<std::string> longRun = {
      "simulate",   kPaper,       "--scenario",    "fig9",
      "--duration", "1000",       "--output-step", "0.01",
      "-o",         out.string(), "--plot",        (scratch() / "interrupted.png").string()};
  // Signalled once the run has written 100 kB into the temporary beside the output.
  const auto started = [&] {
    for (const auto& entry : fs::directory_iterator(scratch())) {
      if (entry.path().filename().string().rfind(".interrupted.csv.tmp", 0) == 0 &&
          entry.file_size() > 100000)
        return true;
    }
    return false;
  };
  for (const int signal : {SIGINT, SIGTERM}) {
    const Run r = run(longRun, signal, started, env);
    INFO(r.err);
    CHECK(r.status == 128 + signal);
    CHECK(contains(r.err, "partial run"));
    REQUIRE(fs::exists(out));
    const std::string csv = slurp(out);
    const long rows = std::count(csv.begin(), csv.end(), '\n');
    CHECK(rows > 100);
    CHECK(rows < 100001);
    CHECK(csv.back() == '\n');
    CHECK_FALSE(fs::exists(scratch() / "interrupted.png"));
    CHECK(fs::is_empty(tmp));
    CHECK(noTemporaries(scratch()));
  }
  // Interrupted while writing to standard output with a plot: nothing left in TMPDIR.
  const Run toStdout = run(
      {"simulate", kPaper, "--duration", "1000", "--output-step", "0.01", "--plot",
       (scratch() / "p.png").string()},
      SIGINT,
      [&] {
        return fs::exists(scratch() / "stdout.txt") &&
               fs::file_size(scratch() / "stdout.txt") > 100000;
      },
      env);
  CHECK(toStdout.status == 130);
  CHECK(fs::is_empty(tmp));
  CHECK(noTemporaries(scratch()));
}

#if defined(__SANITIZE_ADDRESS__)
#define FLEXLINK_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FLEXLINK_TEST_ASAN 1
#endif
#endif

// ---- The second audit (overrides, tables, sweeps, joint motion, signals): one case per class of
// defect it found. Each failed before the fix (the comment says how).

namespace {

/// Nested aliases: 9^7 = 4782969 nodes once expanded, from about 240 bytes.
std::string aliasBomb(bool flow) {
  std::string text = flow ? "{" : "";
  const std::string names = "abcdefg";
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string item = k == 0 ? "x" : std::string("*") + names[k - 1];
    std::string list = "[";
    for (int i = 0; i < 9; ++i) list += (i ? "," : "") + item;
    list += "]";
    const std::string anchor = k + 1 < names.size() ? std::string("&") + names[k] + " " : "";
    text += flow ? (k ? ", " : "") + std::string(1, names[k]) + ": " + anchor + list
                 : std::string(1, names[k]) + ": " + anchor + list + "\n";
  }
  return text + (flow ? "}" : "");
}

/// Runs the CLI with its address space limited to `megabytes` (fork, setrlimit, exec).
Run runLimited(const std::vector<std::string>& arguments, long megabytes) {
  const fs::path out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const struct rlimit limit = {static_cast<rlim_t>(megabytes) << 20,
                                 static_cast<rlim_t>(megabytes) << 20};
    ::setrlimit(RLIMIT_AS, &limit);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644),
              e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(o, 1);
    ::dup2(e, 2);
    std::vector<std::string> words = {FLEXLINK_CLI};
    words.insert(words.end(), arguments.begin(), arguments.end());
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    ::execv(FLEXLINK_CLI, argv.data());
    ::_exit(127);
  }
  int raw = 0;
  struct rusage usage {};
  ::wait4(child, &raw, 0, &usage);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -WTERMSIG(raw), slurp(out), slurp(err), 0.0,
          usage.ru_maxrss};
}

/// A torque CSV of `rows` rows t,u1 (one link).
fs::path torqueCsv(const std::string& name, int rows) {
  std::string text = "t,u1\n";
  text.reserve(static_cast<std::size_t>(rows) * 12);
  for (int k = 0; k < rows; ++k) text += std::to_string(k) + ",0.1\n";
  return write(name, text);
}

const std::string kOneLinkArm =
    "links:\n  - {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2, hub_mass: 1.0, "
    "hub_inertia: 0.1}\n";

}  // namespace

TEST_CASE("YAML aliases are counted wherever YAML is read: --set values and sweep files",
          "[cli][safety][limits]") {
  // before: the --set value expanded to gigabytes (bad_alloc, exit 1) and so did the sweep file
  const Run set = run({"simulate", kPaper, "--set", "payload.mass=" + aliasBomb(true)});
  INFO(set.err);
  CHECK(aliasBomb(true).size() < 260);
  CHECK(set.status == 2);
  CHECK(contains(set.err, "(override payload.mass):1:"));
  CHECK(contains(set.err, "expands to more than 65536 YAML nodes"));
  CHECK(set.seconds < 10);
  CHECK(set.maxResidentKb < 400000);
  const fs::path sweep =
      write("bomb.sweep.yaml", aliasBomb(false) + "runs:\n  - {payload.mass: *f}\n");
  const Run s = run({"sweep", kPaper, sweep.string()});
  INFO(s.err);
  CHECK(s.status == 2);
  CHECK(contains(s.err, sweep.string() + ":"));
  CHECK(contains(s.err, "expands to more than"));
  CHECK(s.maxResidentKb < 400000);
  // within the file's bound, but a value longer than an override may be
  std::string inner = "[1,1,1,1,1,1,1,1,1,1]";
  for (int k = 0; k < 4; ++k) {
    std::string next = "[";
    for (int i = 0; i < 10; ++i) next += (i ? "," : "") + inner;
    inner = next + "]";
  }
  const fs::path wide = write("wide.sweep.yaml", "runs:\n  - {payload.mass: " + inner + "}\n");
  const Run w = run({"sweep", kPaper, wide.string()});
  INFO(w.err);
  CHECK(w.status == 2);
  CHECK(contains(w.err,
                 "wide.sweep.yaml:2:20: runs[0].payload.mass: the value is longer than 65536"));
}

TEST_CASE("setup is bounded: a table named again is shared, rows count over all scenarios",
          "[cli][safety][limits]") {
  torqueCsv("rows.csv", 200000);
  const auto arm = [&](int scenarios) {
    std::string text = kOneLinkArm + "scenarios:\n";
    for (int k = 0; k < scenarios; ++k)
      text += "  s" + std::to_string(k) +
              ": {torque: {type: csv, file: " + (k % 2 ? "./rows.csv" : "rows.csv") +
              "}, duration: 0.1, output_step: 0.01}\n";
    return write("rows" + std::to_string(scenarios) + ".yaml", text);
  };
  // 9 x 200000 rows: read once (one file, two names), within the budget of 2000000 rows
  const Run within = run({"modes", arm(9).string()});
  INFO(within.err);
  CHECK(within.status == 0);
  CHECK(within.maxResidentKb < 1500000);
  // 11 x 200000: beyond it (before: accepted, each scenario parsing and holding its copy)
  const Run beyond = run({"modes", arm(11).string()});
  INFO(beyond.err);
  CHECK(beyond.status == 2);
  CHECK(contains(beyond.err, "scenarios.s10.torque.file"));
  CHECK(contains(beyond.err, "more than 2000000 rows in all"));
}

TEST_CASE("a signal during setup stops it at once", "[cli][safety][signals]") {
  torqueCsv("setup.csv", 1000000);
  const fs::path arm =
      write("setup.yaml", kOneLinkArm +
                              "scenarios:\n  s: {torque: {type: csv, file: setup.csv}, "
                              "duration: 1000, output_step: 0.01}\n");
  const fs::path out = write("setup-out.csv", "previous\n");
  const auto start = std::chrono::steady_clock::now();
  const Run r = run({"simulate", arm.string(), "-o", out.string()}, SIGINT, [&] {
    return std::chrono::steady_clock::now() - start > std::chrono::milliseconds(100);
  });
  INFO(r.err);
  CHECK(r.status == 130);
  // before: the setup went on, then the run stopped at its first sample
  CHECK(contains(r.err, "interrupted during setup"));
  CHECK(slurp(out) == "previous\n");
  CHECK(noTemporaries(scratch()));
}

TEST_CASE("every failure of a sweep case is a row, out of memory included",
          "[cli][safety][sweep]") {
#ifdef FLEXLINK_TEST_ASAN
  WARN("skipped under AddressSanitizer (its shadow memory needs an unlimited address space)");
  return;
#endif
  // case 1 reads a table of 1000000 rows, more than the address space allows; cases 0 and 2 fit
  torqueCsv("big.csv", 1000000);
  const fs::path arm =
      write("oom.yaml", kOneLinkArm +
                            "scenarios:\n  s: {torque: {type: constant, value: [0.1]}, "
                            "duration: 0.05, output_step: 0.01}\n");
  const fs::path sweep =
      write("oom.sweep.yaml",
            "runs:\n  - {}\n  - {scenarios.s.torque: {type: csv, file: big.csv}}\n  - {}\n");
  for (const std::string jobs : {"1", "2"}) {
    const fs::path table = scratch() / ("oom" + jobs + ".csv");
    const Run r = runLimited(
        {"sweep", arm.string(), sweep.string(), "--jobs", jobs, "-o", table.string()}, 160);
    INFO(r.err);
    // before: --jobs 2 aborted (SIGABRT, no table), --jobs 1 lost every row (exit 1)
    CHECK(r.status == 0);
    const std::string csv = slurp(table);
    INFO(csv);
    CHECK(std::count(csv.begin(), csv.end(), '\n') == 4);
    CHECK(contains(csv, "\n1,\"{type: csv, file: big.csv}\",failed,"));
    CHECK(contains(csv, "out of memory"));
    CHECK(contains(csv, "\n0,,ok,"));
    CHECK(contains(csv, "\n2,,ok,"));
  }
  CHECK(noTemporaries(scratch()));
}

TEST_CASE("an output (-o) never replaces an input of the run: torque CSVs and sweep files",
          "[cli][safety][outputs]") {
  const fs::path csv = write("inputs-torque.csv", "t,u1\n0,0.1\n");
  const fs::path arm =
      write("inputs.yaml", kOneLinkArm +
                               "scenarios:\n  s: {torque: {type: csv, file: inputs-torque.csv}, "
                               "duration: 0.05, output_step: 0.01}\n");
  const fs::path sweep = write("inputs.sweep.yaml", "grid:\n  payload.mass: [0.0, 0.1]\n");
  // before: the torque CSV was replaced by the run's samples
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"simulate", arm.string(), "-o", csv.string()},
           {"simulate", arm.string(), "-o", (scratch() / "." / "inputs-torque.csv").string()},
           {"sweep", arm.string(), sweep.string(), "-o", csv.string()},
           {"sweep", arm.string(), sweep.string(), "-o", sweep.string()}}) {
    const Run r = run(args);
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(contains(r.err, "is the input file"));
  }
  CHECK(slurp(csv) == "t,u1\n0,0.1\n");
  CHECK(slurp(sweep) == "grid:\n  payload.mass: [0.0, 0.1]\n");
  // a plot named as a table the run reads (a CSV may have any name)
  const fs::path svg = write("table.svg", "t,u1\n0,0.1\n");
  const fs::path plotted =
      write("plotted.yaml", kOneLinkArm +
                                "scenarios:\n  s: {torque: {type: csv, file: table.svg}, "
                                "duration: 0.05, output_step: 0.01}\n");
  const Run plot = run({"simulate", plotted.string(), "--plot", svg.string()});
  INFO(plot.err);
  CHECK(plot.status == 2);
  CHECK(contains(plot.err, "is the input file"));
  CHECK(slurp(svg) == "t,u1\n0,0.1\n");
}

TEST_CASE("signals and progress are seen inside the integration, between samples far apart",
          "[cli][safety][signals]") {
  const fs::path out = scratch() / "far.csv";
  const auto start = std::chrono::steady_clock::now();
  const auto after = [&](int ms) {
    return [&start, ms] {
      return std::chrono::steady_clock::now() - start > std::chrono::milliseconds(ms);
    };
  };
  // 20000 s of Fig. 9 in one output step: minutes of RK4 (before: neither stopped nor reported)
  const Run r = run({"simulate", kPaper, "--scenario", "fig9", "--duration", "20000",
                     "--output-step", "20000", "-o", out.string()},
                    SIGINT, after(5600));
  INFO(r.err);
  CHECK(r.status == 130);
  CHECK(contains(r.err, "flexlink: t = "));  // the progress line, every 5 s of wall time
  CHECK(contains(r.err, "partial run"));
  CHECK(r.seconds < 8);
  CHECK(slurp(out).rfind("t,theta1", 0) == 0);  // the sample at t = 0, kept
  // a sweep of such cases stops too, and its summary says what is missing
  const fs::path sweep = write("far.sweep.yaml",
                               "grid:\n  scenarios.fig9.duration: [20000, 20001, 20002]\n"
                               "  scenarios.fig9.output_step: [1]\n");
  const auto sweepStart = std::chrono::steady_clock::now();
  const Run s =
      run({"sweep", kPaper, sweep.string(), "--jobs", "1", "-o",
           (scratch() / "far-table.csv").string()},
          SIGINT, [&] {
            return std::chrono::steady_clock::now() - sweepStart > std::chrono::milliseconds(1500);
          });
  INFO(s.err);
  CHECK(s.status == 130);
  CHECK(contains(s.err, "interrupted by SIGINT: 3 of the shard's cases not in the table"));
  CHECK(s.seconds < 5);
  CHECK(noTemporaries(scratch()));
}

TEST_CASE("an override of a node shared through an alias changes only its own place",
          "[cli][safety][overrides]") {
  using flexlink::tools::readArmText;
  const std::string yaml =
      "links:\n  - &link {length: 0.5, density: 0.2, rigidity: 1.0, modes: 2}\n  - *link\n"
      "scenarios:\n  a: &s {duration: 0.5, output_step: 0.1}\n  b: *s\n";
  // before: links[0].modes=3 also gave the second link (written *link) 3 modes
  const auto file = readArmText(yaml, "shared.yaml", {{"links[0].modes", "3"}});
  CHECK(file.arm.links[0].modes == 3);
  CHECK(file.arm.links[1].modes == 2);
  const auto second = readArmText(yaml, "shared.yaml",
                                  {{"links[1].rigidity", "2.0"}, {"scenarios.b.duration", "1.0"}});
  CHECK(second.arm.links[0].rigidity == 1.0);
  CHECK(second.arm.links[1].rigidity == 2.0);
  CHECK(second.scenario("a").duration == 0.5);
  CHECK(second.scenario("b").duration == 1.0);
  // the file's own places are still named in an error outside the override
  try {
    (void)readArmText(yaml + "gravity: [0, 1e9]\n", "shared.yaml", {{"links[0].modes", "3"}});
    FAIL("accepted");
  } catch (const flexlink::tools::InputError& e) {
    CHECK(contains(e.what(), "shared.yaml:7:"));
  }
}

TEST_CASE("runs far outside their model say so; the paper's runs do not",
          "[cli][safety][validity]") {
  // a soft link thrown 20 rad in 0.1 s: tip deflections of metres on a 0.5 m link, where the
  // first-order B stays definite (before: exit 0, sweep status ok, not a word)
  const fs::path arm =
      write("thrown.yaml",
            "links:\n  - {length: 0.5, density: 0.2, rigidity: 0.001, modes: 2, hub_mass: 1.0, "
            "hub_inertia: 0.1}\nscenarios:\n  throw:\n    joint_motion: {type: rest_to_rest, "
            "amplitude: [20.0], duration: 0.1}\n    duration: 0.5\n    output_step: 0.01\n");
  const Run r = run({"simulate", arm.string(), "-o", (scratch() / "thrown.csv").string()});
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(contains(r.err, "warning: outside the first_order model: the tip deflection of link 1"));
  CHECK(contains(r.err, "try model: geometrically_exact"));
  const fs::path sweep = write(
      "thrown.sweep.yaml", "grid:\n  scenarios.throw.joint_motion.amplitude: [[20.0], [0.01]]\n");
  const Run s = run({"sweep", arm.string(), sweep.string()});
  INFO(s.err);
  CHECK(s.status == 0);
  CHECK(contains(s.out, "\n0,[20.0],outside_model,"));
  CHECK(contains(s.out, "\n1,[0.01],ok,"));
  CHECK(contains(s.err, "1 outside the model"));
  const Run paper = run({"simulate", kPaper, "--scenario", "fig9", "-o", "/dev/null"});
  CHECK(paper.status == 0);
  CHECK_FALSE(contains(paper.err, "warning"));
}

TEST_CASE("the contract: exit 2, located messages, the documented rules hold",
          "[cli][safety][contract]") {
  // a non-UTF-8 --set value with --format json (before: exit 1 from the JSON writer)
  const Run utf = run({"simulate", kPaper, "--format", "json", "--set", "name=caf\xe9"});
  INFO(utf.err);
  CHECK(utf.status == 2);
  CHECK(contains(utf.err, "(override name):1:4: not UTF-8"));
  const Run located = run({"simulate", kPaper, "--set", "payload.mass=-1"});
  CHECK(located.status == 2);
  CHECK(contains(located.err, "(override)"));
  CHECK_FALSE(contains(located.err, ":0:0"));
  // a joint-motion table that starts moving (before: refused, qd must be 0)
  const fs::path table =
      write("moving.yaml", kOneLinkArm +
                               "scenarios:\n  m:\n    joint_motion: {type: table, times: [0, 1], "
                               "positions: [[0], [0.5]], rates: [[0.5], [0.5]], "
                               "accelerations: [[0], [0]]}\n    duration: 1\n"
                               "    output_step: 0.1\n");
  const Run moving = run({"simulate", table.string(), "-o", "-"});
  INFO(moving.err);
  CHECK(moving.status == 0);
  const Run wrongStart = run({"simulate", table.string(), "--qd0", "0,0,0"});
  CHECK(wrongStart.status == 2);
  CHECK(contains(wrongStart.err, "position and rate at t = 0 (q[0] = 0, qd[0] = 0.5)"));
  // the README's --set example, and deg on the joints of --q0
  const Run readme = run({"simulate", kPaper, "--scenario", "fig9", "--duration", "0.1", "--set",
                          "payload.mass=0.2", "--set", "links[1].rigidity=2.0", "--set",
                          "scenarios.fig9.torque.amplitude=[0.1, 0.1]", "-o", "/dev/null"});
  INFO(readme.err);
  CHECK(readme.status == 0);
  const fs::path one = write("deg.yaml", kOneLinkArm);
  const Run deg = run({"simulate", one.string(), "--q0", "30deg,0,0", "--duration", "0.01",
                       "--output-step", "0.01", "-o", "-"});
  INFO(deg.err);
  CHECK(deg.status == 0);
  CHECK(contains(deg.out, "\n0,0.52359877559829"));
  const Run degDeflection = run({"simulate", one.string(), "--q0", "0,1deg,0"});
  CHECK(degDeflection.status == 2);
  CHECK(contains(degDeflection.err, "entry 2 ('1deg') is not a joint angle"));
  // shards: the message states the rule
  const fs::path sweep = write("shard.sweep.yaml", "grid:\n  payload.mass: [0.0, 0.1]\n");
  for (const std::string shard : {"2/2", "1/0", "1234567/9", "a/b"}) {
    const Run r = run({"sweep", kPaper, sweep.string(), "--shard", shard});
    CHECK(r.status == 2);
    CHECK(contains(r.err, "whole numbers of at most 6 digits with 0 <= I < N"));
  }
  // a sweep file: one document, no repeated key
  const Run twice = run({"sweep", kPaper,
                         write("twice.sweep.yaml",
                               "grid:\n  payload.mass: [0]\n"
                               "grid:\n  payload.mass: [1]\n")
                             .string()});
  CHECK(twice.status == 2);
  CHECK(contains(twice.err, ":3:1: grid: duplicate key"));
  const Run documents =
      run({"sweep", kPaper,
           write("docs.sweep.yaml", "grid:\n  payload.mass: [0]\n---\nruns: [{}]\n").string()});
  CHECK(documents.status == 2);
  CHECK(contains(documents.err, "second YAML document"));
}

TEST_CASE("a mistyped name is answered with the nearest valid one", "[cli][messages]") {
  const Run key = run({"simulate", kPaper, "--set", "links[0].mdoes=3"});
  INFO(key.err);
  CHECK(key.status == 2);
  CHECK(contains(key.err, "links[0].mdoes: unknown key; did you mean 'modes'?"));
  const Run dotted = run({"simulate", kPaper, "--set", "links.0.modes=3"});
  CHECK(dotted.status == 2);
  CHECK(contains(dotted.err, "links is a list: write links[0].modes"));
  const Run scenario = run({"simulate", kPaper, "--scenario", "fgi9"});
  CHECK(scenario.status == 2);
  CHECK(contains(scenario.err, "unknown scenario 'fgi9'; did you mean 'fig9'?"));
  const Run option = run({"simulate", kPaper, "--duartion", "1"});
  CHECK(option.status == 2);
  CHECK(contains(option.err, "unknown option --duartion; did you mean '--duration'?"));
  const Run command = run({"simualte", kPaper});
  CHECK(command.status == 2);
  CHECK(contains(command.err, "unknown command 'simualte'; did you mean 'simulate'?"));
  const Run choice = run({"simulate", kPaper, "--set", "model=nonlinaer"});
  CHECK(choice.status == 2);
  CHECK(contains(choice.err, "did you mean 'nonlinear'?"));
  const Run output = run(
      {"sweep", kPaper,
       write("typo.sweep.yaml", "grid:\n  payload.mass: [0]\noutputs: [final_tpi]\n").string()});
  CHECK(output.status == 2);
  CHECK(contains(output.err, "unknown output; did you mean 'final_tip'?"));
  // nothing close: no guess
  const Run far = run({"simulate", kPaper, "--set", "links[0].zzzzzzzz=3"});
  CHECK(far.status == 2);
  CHECK_FALSE(contains(far.err, "did you mean"));
}

TEST_CASE("an override path through a value says what the path should look like",
          "[cli][messages]") {
  const Run r = run({"simulate", kPaper, "--set", "payload.mass.value=3"});
  INFO(r.err);
  CHECK(r.status == 2);
  CHECK(contains(r.err,
                 "payload.mass is a value, not a mapping: it has no key 'value' "
                 "(write payload.mass=VALUE to change it)"));
}

TEST_CASE("animate: a page from recorded runs, hostile CSVs and names refused or escaped",
          "[cli][animate]") {
  const fs::path csv = scratch() / "fig9.csv";
  REQUIRE(run({"simulate", kPaper, "--scenario", "fig9", "--duration", "0.5", "-o", csv.string()})
              .status == 0);
  const fs::path page = scratch() / "view.html";
  const Run made = run({"animate", kPaper, csv.string(), "-o", page.string()});
  INFO(made.err);
  REQUIRE(made.status == 0);
  const std::string text = slurp(page);
  CHECK(contains(text, "\"label\":\"fig9.csv\",\"model\":\"first_order\",\"links\":2"));
  CHECK(contains(made.err, "1 run (501 frames) animated to"));
  // a title that tries to end the script element, and a file name with markup, are escaped
  const fs::path hostile = scratch() / "<b>&\"'.csv";
  fs::copy_file(csv, hostile, fs::copy_options::overwrite_existing);
  REQUIRE(run({"animate", kPaper, hostile.string(), "--title", "</script><script>alert(1)</script>",
               "-o", page.string()})
              .status == 0);
  const std::string escaped = slurp(page);
  CHECK_FALSE(contains(escaped, "<script>alert"));
  CHECK_FALSE(contains(escaped, "<b>"));
  CHECK(contains(escaped, "\\u003c/script\\u003e\\u003cscript\\u003ealert(1)"));
  CHECK(contains(escaped, "\\u003cb\\u003e\\u0026\\\"'.csv"));
  // bad CSVs: located, exit 2, the page untouched
  const std::string before = slurp(page);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"t,theta1,theta2\n0,0,0\n", ":1:1: no column delta1_1"},
      {"t,theta1,theta2,delta1_1,delta1_2,delta2_1,delta2_2\n0,0,0,0,0,0,0\n0.1,0,nan,0,0,0,0\n",
       ":3:7: expected a finite number, got 'nan'"},
      {"t,theta1,theta2,delta1_1,delta1_2,delta2_1,delta2_2\n0.1,0,0,0,0,0,0\n0.1,0,0,0,0,0,0\n",
       ":3:1: the times must increase"},
      {"t,theta1,theta2,delta1_1,delta1_2,delta2_1,delta2_2\n0,0,0\n", ":2:1: expected 7 cells"},
      {"x,y\n", ":1:1: expected the header of a run"},
      {"", ":1:1: empty file"}};
  for (const auto& [content, message] : bad) {
    const Run r =
        run({"animate", kPaper, write("bad-run.csv", content).string(), "-o", page.string()});
    INFO(r.err);
    CHECK(r.status == 2);
    CHECK(contains(r.err, "bad-run.csv" + message));
  }
  CHECK(slurp(page) == before);
  // -o never an input; usage errors
  const fs::path named = scratch() / "run.html";  // (a CSV may have any name)
  fs::copy_file(csv, named, fs::copy_options::overwrite_existing);
  CHECK(contains(run({"animate", kPaper, named.string(), "-o", named.string()}).err,
                 "is the input file"));
  CHECK(slurp(named) == slurp(csv));
  CHECK(run({"animate", kPaper, csv.string(), "-o", (scratch() / "v.csv").string()}).status == 2);
  CHECK(contains(run({"animate", kPaper, "-o", page.string()}).err, "missing RUN.csv"));
  CHECK(contains(run({"animate", kPaper, csv.string(), kPaper, "-o", page.string()}).err,
                 "no RUN.csv after it"));
  CHECK(contains(run({"animate", kPaper, csv.string(), "--points", "1", "-o", page.string()}).err,
                 "expected a whole number in 2..100"));
  CHECK(contains(run({"animate", kPaper, csv.string(), "--frames", "0.1,x", "-o",
                      (scratch() / "s.svg").string()})
                     .err,
                 "'x' is not a finite number"));
  // a run of another arm: the coordinates do not match
  const fs::path one = write("one.yaml", kOneLinkArm);
  CHECK(contains(run({"animate", one.string(), csv.string(), "-o", page.string()}).err,
                 "was the run made with this arm file?"));
}

TEST_CASE("animate --frames draws a still; simulate --animate writes the page of its run",
          "[cli][animate]") {
  const fs::path csv = scratch() / "still.csv";
  REQUIRE(run({"simulate", kPaper, "--scenario", "fig9", "--duration", "1", "-o", csv.string()})
              .status == 0);
  const fs::path strip = scratch() / "strip.svg";
  const Run drawn =
      run({"animate", kPaper, csv.string(), "--frames", "0,0.5,1", "-o", strip.string()});
  INFO(drawn.err);
  REQUIRE(drawn.status == 0);
  const std::string svg = slurp(strip);
  CHECK(contains(svg, "<svg"));
  CHECK(contains(svg, "t = 0.5 s"));
  const fs::path page = scratch() / "simulated.html";
  const Run simulated = run({"simulate", kPaper, "--scenario", "fig9", "--duration", "0.2",
                             "--animate", page.string(), "-o", "/dev/null"});
  INFO(simulated.err);
  REQUIRE(simulated.status == 0);
  CHECK(contains(slurp(page), "\"label\":\"scenario fig9\""));
  CHECK(run({"simulate", kPaper, "--animate", (scratch() / "x.png").string()}).status == 2);
}

TEST_CASE("an alias inside the node it names is refused, not followed forever",
          "[cli][safety][aliases]") {
  // found by the override fuzzer: `&e [*e]` is a node that contains itself
  const Run value = run({"simulate", kPaper, "--set", "payload.extra={e: &e [1, *e]}"});
  INFO(value.err);
  CHECK(value.status == 2);
  CHECK(contains(value.err, "(override payload.extra):1:12: an alias inside the node it names"));
  const Run file = run({"modes", write("cycle.yaml",
                                       "name: cycle\nlinks: &l [{length: 0.5, density: 0.2, "
                                       "rigidity: 1.0, modes: 1, extra: *l}]\n")
                                     .string()});
  CHECK(file.status == 2);
  CHECK(contains(file.err, "cycle.yaml:2:72: an alias inside the node it names"));
  const Run sweep =
      run({"sweep", kPaper,
           write("cycle.sweep.yaml", "grid: &g\n  payload.mass: [0.1, *g]\n").string()});
  CHECK(sweep.status == 2);
  CHECK(contains(sweep.err, "an alias inside the node it names"));
}
