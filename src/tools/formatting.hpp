// Output formatting of the flexlink CLI in one place: numbers, JSON values, column and model
// names, and the sample writer of simulate.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "flexlink/flexlink.hpp"
#include "loaded_arm.hpp"
#include "output.hpp"

namespace flexlink::tools {

using Json = nlohmann::ordered_json;

/// Shortest text that reads back as the same double.
void appendNumber(std::string& out, double value);
/// "first_order", "nonlinear" or "geometrically_exact" (the YAML key's values).
const char* modelName(const DynamicArm& arm);
/// The CSV column of coordinate k or of its rate ("theta1", "ddelta1_2").
std::string columnName(const DynamicArm& arm, int k, bool rate);
Json matrixJson(const Eigen::MatrixXd& m);
Json vectorJson(const Eigen::VectorXd& v);

/// Streams the samples of a run to `out` as CSV rows or as the rows of a JSON document (and every
/// `plotEvery`-th, with the last, as CSV to `plot`), keeping only the energy statistics in
/// memory; stops the run on SIGINT/SIGTERM; a progress line on stderr every 5 s of a long run.
class SampleWriter : public SampleSink {
 public:
  SampleWriter(std::ostream& out, bool json, std::ostream* plot, long plotEvery, double endTime)
      : out_(out), json_(json), plot_(plot), plotEvery_(std::max(1L, plotEvery)), end_(endTime) {}
  /// Between samples: a signal stops the run, and the progress line comes on wall time.
  bool keepRunning(double t) noexcept override {
    if (interrupted()) return false;
    progress(t);
    return true;
  }
  void sample(const Sample& s) override {
    throwIfInterrupted();
    row_.clear();
    appendNumber(row_, s.t);
    for (Eigen::Index i = 0; i < s.q.size(); ++i) appendNumber(row_ += ',', s.q(i));
    for (Eigen::Index i = 0; i < s.qd.size(); ++i) appendNumber(row_ += ',', s.qd(i));
    appendNumber(row_ += ',', s.tip(0));
    appendNumber(row_ += ',', s.tip(1));
    appendNumber(row_ += ',', s.energy);
    for (Eigen::Index i = 0; i < s.u.size(); ++i) appendNumber(row_ += ',', s.u(i));
    for (Eigen::Index i = 0; i < s.tipDeflection.size(); ++i)
      appendNumber(row_ += ',', s.tipDeflection(i));
    if (json_) {
      out_ << (count_ ? ",\n  [" : "\n  [") << row_ << ']';
    } else {
      out_ << row_ << '\n';
    }
    if (!out_) throw Error("writing the output failed (disk full?)");
    plotPending_ = plot_ && count_ % plotEvery_ != 0;
    if (plot_ && !plotPending_) *plot_ << row_ << '\n';
    if (count_ == 0) firstEnergy_ = s.energy;
    drift_ = std::max(drift_, std::abs(s.energy - firstEnergy_));
    lastTime_ = s.t;
    ++count_;
    if (count_ % 1024 == 0) progress(lastTime_);
  }
  /// Writes the last sample to the plot data if the decimation skipped it.
  void finish() {
    if (plotPending_) *plot_ << row_ << '\n';
    plotPending_ = false;
  }
  std::size_t size() const noexcept { return count_; }
  double lastTime() const noexcept { return lastTime_; }
  double relativeEnergyDrift() const noexcept {
    return firstEnergy_ == 0.0 ? drift_ : drift_ / std::abs(firstEnergy_);
  }

 private:
  /// Every 5 s of wall time: where the integration is (t), and the samples written.
  void progress(double t) noexcept {
    const auto now = std::chrono::steady_clock::now();
    if (now - lastProgress_ < std::chrono::seconds(5)) return;
    lastProgress_ = now;
    std::fprintf(stderr, "flexlink: t = %.6g of %.6g s (%.0f%%), %zu samples, %.1f s wall\n", t,
                 end_, end_ > 0 ? 100.0 * t / end_ : 100.0, count_,
                 std::chrono::duration<double>(now - start_).count());
  }

  std::ostream& out_;
  bool json_;
  std::ostream* plot_;
  long plotEvery_;
  double end_;
  std::size_t count_ = 0;
  std::string row_;
  bool plotPending_ = false;
  double firstEnergy_ = 0.0, drift_ = 0.0, lastTime_ = 0.0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point lastProgress_ = start_;
};

}  // namespace flexlink::tools
