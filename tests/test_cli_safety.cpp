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
