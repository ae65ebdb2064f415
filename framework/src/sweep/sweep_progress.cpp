#include "cohandle/sweep/sweep_progress.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include <unistd.h>

namespace cohandle {

namespace {

std::string seconds_text(double s) {
  char text[32];
  if (s < 100) {
    std::snprintf(text, sizeof text, "%.1f s", s);
  } else if (s < 6000) {
    std::snprintf(text, sizeof text, "%.0f min %02.0f s", std::floor(s / 60), std::fmod(std::floor(s), 60.0));
  } else {
    std::snprintf(text, sizeof text, "%.1f h", s / 3600);
  }
  return text;
}

}  // namespace

std::string format_sweep_status(const SweepStatus& s) {
  std::string text = std::to_string(s.done) + "/" + std::to_string(s.total) + " runs";
  if (s.failed > 0) text += ", " + std::to_string(s.failed) + " failed";
  if (!s.running.empty()) {
    // A long list would wrap the redrawn line: the first few, then how many more.
    constexpr std::size_t kShown = 4;
    text += ", running";
    for (std::size_t i = 0; i < s.running.size() && i < kShown; ++i) text += " " + s.running[i];
    if (s.running.size() > kShown) text += " +" + std::to_string(s.running.size() - kShown) + " more";
  }
  text += ", " + seconds_text(s.elapsed_seconds);
  if (s.done < s.total) {
    text += s.seconds_left < 0 ? ", time left not known yet" : ", about " + seconds_text(s.seconds_left) + " left";
  }
  return text;
}

double estimate_seconds_left(const std::vector<double>& durations, int pending, const std::vector<double>& running_elapsed,
                             int jobs) {
  if (durations.empty()) return -1;
  const double mean = std::accumulate(durations.begin(), durations.end(), 0.0) / static_cast<double>(durations.size());
  double work = mean * pending;
  for (double e : running_elapsed) work += std::max(0.0, mean - e);
  const int active = pending + static_cast<int>(running_elapsed.size());
  if (active == 0) return 0;
  return work / static_cast<double>(std::max(1, std::min(jobs, active)));
}

SweepProgress::SweepProgress(int /*total*/, bool quiet, double log_interval_seconds)
    : quiet_(quiet), tty_(isatty(fileno(stderr)) != 0), log_interval_(log_interval_seconds),
      last_(std::chrono::steady_clock::now()) {}

void SweepProgress::report(const SweepStatus& status, bool event) {
  if (quiet_) return;
  auto now = std::chrono::steady_clock::now();
  double since = std::chrono::duration<double>(now - last_).count();
  double interval = tty_ ? 0.2 : log_interval_;
  if (!event && since < interval) return;
  last_ = now;
  if (tty_) {
    std::fprintf(stderr, "\r\033[K[sweep] %s", format_sweep_status(status).c_str());
    drawn_ = true;
  } else {
    std::fprintf(stderr, "sweep: %s\n", format_sweep_status(status).c_str());
  }
  std::fflush(stderr);
}

void SweepProgress::message(const std::string& line) {
  if (quiet_) return;
  if (tty_ && drawn_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "%s\n", line.c_str());
  drawn_ = false;
  std::fflush(stderr);
}

void SweepProgress::finish(const SweepStatus& status) {
  if (quiet_) return;
  if (tty_) {
    std::fprintf(stderr, "\r\033[K[sweep] %s\n", format_sweep_status(status).c_str());
  } else {
    std::fprintf(stderr, "sweep: %s (done)\n", format_sweep_status(status).c_str());
  }
  drawn_ = false;
  std::fflush(stderr);
}

}  // namespace cohandle
