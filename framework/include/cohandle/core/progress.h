#pragma once
// Progress: reports long work as "stage: done/total <unit>, elapsed".
//
// On a terminal (stderr is a tty) it redraws one line in place; otherwise it writes plain log
// lines, at most one every `log_interval_seconds` plus the final one. Thread-safe.
#include <chrono>
#include <cstddef>
#include <mutex>
#include <string>

#include "cohandle/export.h"

namespace cohandle {

class COHANDLE_EXPORT Progress {
 public:
  /// `quiet` suppresses all output; `unit` names what is counted ("shapes", "steps", ...).
  Progress(std::string stage, std::size_t total, bool quiet = false, std::string unit = "shapes",
           double log_interval_seconds = 2.0);
  ~Progress();

  /// Marks `count` more items done.
  void advance(std::size_t count = 1);
  /// Sets the absolute count.
  void update(std::size_t done, std::size_t total);
  /// Writes the final line (called by the destructor if not called before).
  void finish();
  double elapsed_seconds() const;

 private:
  void report(bool final);

  std::string stage_;
  std::string unit_;
  std::size_t total_;
  std::size_t done_ = 0;
  bool quiet_;
  bool tty_;
  bool finished_ = false;
  double log_interval_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_report_;
  std::mutex mutex_;
};

}  // namespace cohandle
