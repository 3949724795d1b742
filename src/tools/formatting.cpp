// Output formatting of the flexlink CLI (formatting.hpp).
#include "formatting.hpp"

#include <pthread.h>
#include <signal.h>

#include <charconv>
#include <vector>

namespace flexlink::tools {

void appendNumber(std::string& out, double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  out.append(buffer, result.ptr);
}

const char* modelName(const DynamicArm& arm) { return flexlink::modelName(arm.model()); }

Json matrixJson(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (int r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}
Json vectorJson(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

SampleWriter::SampleWriter(std::ostream& out, bool json, std::ostream* plot, long plotEvery,
                           double endTime)
    : out_(out), json_(json), plot_(plot), plotEvery_(std::max(1L, plotEvery)), end_(endTime) {
  // the writer thread leaves SIGINT and SIGTERM to the main thread (interrupted())
  sigset_t blocked, previous;
  sigemptyset(&blocked);
  sigaddset(&blocked, SIGINT);
  sigaddset(&blocked, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &blocked, &previous);
  thread_ = std::thread([this] { run(); });
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}

SampleWriter::~SampleWriter() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void SampleWriter::sample(const Sample& s) {
  throwIfInterrupted();
  if (count_ == 0) {
    width_ = static_cast<std::size_t>(1 + s.q.size() + s.qd.size() + 3 + s.u.size() +
                                      s.tipDeflection.size());
    filling_.values.reserve(kBlockRows * width_);
    writing_.values.reserve(kBlockRows * width_);
  }
  std::vector<double>& v = filling_.values;
  if (v.empty()) filling_.firstRow = count_;
  v.push_back(s.t);
  v.insert(v.end(), s.q.data(), s.q.data() + s.q.size());
  v.insert(v.end(), s.qd.data(), s.qd.data() + s.qd.size());
  v.insert(v.end(), {s.tip(0), s.tip(1), s.energy});
  v.insert(v.end(), s.u.data(), s.u.data() + s.u.size());
  v.insert(v.end(), s.tipDeflection.data(), s.tipDeflection.data() + s.tipDeflection.size());
  if (count_ == 0) firstEnergy_ = s.energy;
  drift_ = std::max(drift_, std::abs(s.energy - firstEnergy_));
  lastTime_ = s.t;
  ++count_;
  if (v.size() >= kBlockRows * width_) handOver();
  if (count_ % 1024 == 0) progress(lastTime_);
}

void SampleWriter::handOver() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !pending_; });
  if (!error_.empty()) throw Error(error_);
  std::swap(filling_, writing_);
  filling_.values.clear();
  pending_ = true;
  lock.unlock();
  changed_.notify_all();
}

std::string SampleWriter::finish() {
  try {
    if (!filling_.values.empty()) handOver();
  } catch (const Error&) {  // (the write error: error_, returned below)
  }
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [this] { return !pending_; });
  stopping_ = true;
  lock.unlock();
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  if (plotPending_ && error_.empty()) *plot_ << lastPlotRow_ << '\n';
  plotPending_ = false;
  return error_;
}

void SampleWriter::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    changed_.wait(lock, [this] { return pending_ || stopping_; });
    if (!pending_) return;
    lock.unlock();
    std::string failure;
    if (error_.empty()) {  // (error_ is only written by this thread)
      try {
        write(writing_);
      } catch (const std::exception& e) {
        failure = e.what();
      }
    }
    lock.lock();
    if (!failure.empty()) error_ = failure;
    pending_ = false;
    changed_.notify_all();
  }
}

void SampleWriter::write(const Block& block) {
  const std::size_t rows = block.values.size() / width_;
  for (std::size_t r = 0; r < rows; ++r) {
    const double* x = block.values.data() + r * width_;
    row_.clear();
    appendNumber(row_, x[0]);
    for (std::size_t k = 1; k < width_; ++k) appendNumber(row_ += ',', x[k]);
    const std::size_t index = block.firstRow + r;
    if (json_) {
      out_ << (index ? ",\n  [" : "\n  [") << row_ << ']';
    } else {
      out_ << row_ << '\n';
    }
    if (!out_) throw Error("writing the output failed (disk full?)");
    if (plot_) {
      plotPending_ = index % static_cast<std::size_t>(plotEvery_) != 0;
      if (plotPending_)
        lastPlotRow_ = row_;
      else
        *plot_ << row_ << '\n';
    }
  }
}

void SampleWriter::progress(double t) noexcept {
  const auto now = std::chrono::steady_clock::now();
  if (now - lastProgress_ < std::chrono::seconds(5)) return;
  lastProgress_ = now;
  std::fprintf(stderr, "flexlink: t = %.6g of %.6g s (%.0f%%), %zu samples, %.1f s wall\n", t, end_,
               end_ > 0 ? 100.0 * t / end_ : 100.0, count_,
               std::chrono::duration<double>(now - start_).count());
}

}  // namespace flexlink::tools
