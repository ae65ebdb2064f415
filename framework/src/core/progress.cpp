#include "cohandle/core/progress.h"

#include <cstdio>
#include <unistd.h>

namespace cohandle {

Progress::Progress(std::string stage, std::size_t total, bool quiet, std::string unit, double log_interval_seconds)
    : stage_(std::move(stage)),
      unit_(std::move(unit)),
      total_(total),
      quiet_(quiet),
      tty_(isatty(fileno(stderr)) != 0),
      log_interval_(log_interval_seconds),
      start_(std::chrono::steady_clock::now()),
      last_report_(start_) {}

Progress::~Progress() { finish(); }

double Progress::elapsed_seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::advance(std::size_t count) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ += count;
  report(false);
}

void Progress::update(std::size_t done, std::size_t total) {
  std::lock_guard<std::mutex> lock(mutex_);
  done_ = done;
  total_ = total;
  report(false);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  report(true);
}

void Progress::report(bool final) {
  if (quiet_) return;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_report_).count();
  // A terminal is redrawn often; a log gets a line only every log_interval_ seconds.
  double interval = tty_ ? 0.1 : log_interval_;
  if (!final && since < interval) return;
  last_report_ = now;
  double elapsed = std::chrono::duration<double>(now - start_).count();
  if (tty_) {
    std::fprintf(stderr, "\r\033[K[%s] %zu/%zu %s, %.1f s%s", stage_.c_str(), done_, total_, unit_.c_str(), elapsed,
                 final ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s: %zu/%zu %s, %.1f s%s\n", stage_.c_str(), done_, total_, unit_.c_str(), elapsed,
                 final ? " (done)" : "");
  }
  std::fflush(stderr);
}

}  // namespace cohandle
