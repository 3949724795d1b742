// flexlink sweep (commands.hpp).
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "output.hpp"
#include "sweep.hpp"

namespace flexlink::tools {

int sweepCommand(const Arguments& a) {
  const std::string armText = readBoundedFile(a.file, "a YAML arm file");
  const ArmFile base = readArmText(armText, a.file, a.overrides);  // valid before any case
  SweepSpec spec = readSweepFile(a.second);
  spec.base = a.overrides;
  if (!spec.scenario.empty()) base.scenario(spec.scenario);  // a scenario the file has
  const int links = static_cast<int>(base.arm.links.size());
  std::size_t shard = 0, shards = 1;
  if (a.options.count("--shard")) {
    const std::string text = a.options.at("--shard");
    const std::size_t slash = text.find('/');
    bool ok = slash != std::string::npos && slash > 0 && slash + 1 < text.size() &&
              text.find_first_not_of("0123456789/") == std::string::npos &&
              slash == text.rfind('/') && slash <= 6 && text.size() - slash <= 7;
    if (ok) {
      shard = std::stoul(text.substr(0, slash));
      shards = std::stoul(text.substr(slash + 1));
      ok = shards >= 1 && shard < shards;
    }
    if (!ok)
      throw InputError(
          "--shard: expected I/N, whole numbers of at most 6 digits with 0 <= I < N, "
          "got '" +
          text + "'");
  }
  const double jobsValue =
      rangedOption(a, "--jobs", std::max(1u, std::thread::hardware_concurrency()), 1, 256);
  if (jobsValue != std::floor(jobsValue))
    throw InputError("--jobs: expected a whole number, got '" + a.options.at("--jobs") + "'");
  const long jobs = static_cast<long>(jobsValue);
  const std::string output = option(a, "--output");
  std::vector<std::string> inputs = base.inputs;  // the arm file and its torque CSVs
  inputs.push_back(a.second);
  OutputFile csv(output.empty() ? "-" : output, inputs, "-o");
  // (named variables, not a structured binding: the lambda below captures them)
  const auto range = shardRange(spec.cases(), shard, shards);
  const std::size_t first = range.first, last = range.second;
  std::vector<std::optional<SweepRow>> rows(last - first);
  std::atomic<std::size_t> next{first};
  endSetup();  // from here a signal stops the sweep, the table of the cases done so far kept
  const auto start = std::chrono::steady_clock::now();
  const std::function<bool()> keepRunning = [] { return !interrupted(); };
  std::mutex failureLock;
  std::exception_ptr failure;  // of a worker itself (runSweepCase turns a case's into its row)
  const auto work = [&]() noexcept {
    try {
      for (std::size_t i = next++; i < last && !interrupted(); i = next++)
        rows[i - first] = runSweepCase(armText, a.file, spec, i, links, keepRunning);
    } catch (...) {
      const std::lock_guard<std::mutex> hold(failureLock);
      if (!failure) failure = std::current_exception();
      next = last;  // the other workers stop after their case
    }
  };
  std::vector<std::thread> threads;
  for (long k = 1; k < std::min<long>(jobs, static_cast<long>(last - first)); ++k)
    threads.emplace_back(work);
  work();
  for (auto& t : threads) t.join();
  if (shard == 0) csv.stream() << sweepCsvHeader(spec, links);
  std::size_t written = 0, ok = 0, outside = 0, failed = 0, invalid = 0;
  for (const auto& row : rows) {
    if (!row || row->status == "interrupted") break;  // the table is the rows done in order
    csv.stream() << sweepCsvRow(*row);
    ++written;
    ok += row->status == "ok";
    outside += row->status == "outside_model";
    failed += row->status == "failed";
    invalid += row->status == "invalid";
  }
  csv.commit();  // also after an interrupt or a worker's failure: the rows so far
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t missing = (last - first) - written;
  std::string ending;
  if (interrupted()) {
    ending = std::string("; interrupted by ") +
             (interruptSignal() == SIGINT ? "SIGINT" : "SIGTERM") + ": " + std::to_string(missing) +
             " of the shard's cases not in the table";
  } else if (failure) {
    ending = "; stopped by an error: " + std::to_string(missing) + " cases not in the table";
  }
  std::fprintf(stderr,
               "flexlink: sweep %s: cases %zu..%zu of %zu (shard %zu/%zu), %zu rows (%zu ok, %zu "
               "outside the model, %zu failed, %zu invalid), %ld jobs, wall %.3f s%s%s%s\n",
               a.second.c_str(), first, last == first ? first : last - 1, spec.cases(), shard,
               shards, written, ok, outside, failed, invalid, jobs, wall,
               csv.toStdout() ? "" : ", written to ", csv.toStdout() ? "" : output.c_str(),
               ending.c_str());
  if (interrupted()) return 128 + interruptSignal();
  if (failure) std::rethrow_exception(failure);
  return 0;
}

}  // namespace flexlink::tools
