// Output formatting of the flexlink CLI in one place: numbers, JSON values, column and model
// names, and the sample writer of simulate.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "flexlink/flexlink.hpp"
#include "loaded_arm.hpp"
#include "output.hpp"

namespace flexlink::tools {

using Json = nlohmann::ordered_json;

/// Shortest text that reads back as the same double.
void appendNumber(std::string& out, double value);
/// "first_order", "nonlinear" or "geometrically_exact" (the YAML key's values).
const char* modelName(const DynamicArm& arm);
Json matrixJson(const Eigen::MatrixXd& m);
Json vectorJson(const Eigen::VectorXd& v);

/// Streams the samples of a run to `out` as CSV rows or as the rows of a JSON document (and every
/// `plotEvery`-th, with the last, as CSV to `plot`), keeping only the energy statistics in
/// memory; stops the run on SIGINT/SIGTERM; a progress line on stderr every 5 s of a long run.
/// The rows are formatted and written on a second thread, blocks of samples at a time, while the
/// integration goes on (formatting a row of 20 numbers takes about as long as an RK4 step of
/// the paper's arm); a write error ends the run at the next block, or is finish()'s answer.
class SampleWriter : public SampleSink {
 public:
  SampleWriter(std::ostream& out, bool json, std::ostream* plot, long plotEvery, double endTime);
  ~SampleWriter() override;
  SampleWriter(const SampleWriter&) = delete;
  SampleWriter& operator=(const SampleWriter&) = delete;

  /// Between samples: a signal stops the run, and the progress line comes on wall time.
  bool keepRunning(double t) noexcept override {
    if (interrupted()) return false;
    progress(t);
    return true;
  }
  void sample(const Sample& s) override;
  /// Writes what is left (the last block, the last sample to the plot data if the decimation
  /// skipped it) and stops the writer thread: "" or the write error.
  std::string finish();
  std::size_t size() const noexcept { return count_; }
  double lastTime() const noexcept { return lastTime_; }
  double relativeEnergyDrift() const noexcept {
    return firstEnergy_ == 0.0 ? drift_ : drift_ / std::abs(firstEnergy_);
  }

 private:
  static constexpr std::size_t kBlockRows = 256;
  struct Block {
    std::vector<double> values;  ///< rows of `width` numbers
    std::size_t firstRow = 0;    ///< the row number of its first row (plot decimation, JSON)
  };
  /// Every 5 s of wall time: where the integration is (t), and the samples written.
  void progress(double t) noexcept;
  void handOver();                 ///< the filled block to the writer thread (waits if it is busy)
  void write(const Block& block);  ///< on the writer thread
  void run();                      ///< the writer thread's loop

  std::ostream& out_;
  bool json_;
  std::ostream* plot_;
  long plotEvery_;
  double end_;
  std::size_t width_ = 0, count_ = 0;
  double firstEnergy_ = 0.0, drift_ = 0.0, lastTime_ = 0.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point lastProgress_ = start_;

  Block filling_, writing_;  // the integration fills one while the thread writes the other
  std::string row_, lastPlotRow_;
  bool plotPending_ = false;
  std::mutex mutex_;
  std::condition_variable changed_;
  bool pending_ = false, stopping_ = false;  // (under mutex_)
  std::string error_;                        // (under mutex_) the write error
  std::thread thread_;
};

}  // namespace flexlink::tools
