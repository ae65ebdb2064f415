#pragma once
// SweepProgress: "sweep: done/total runs, running ..., elapsed, about N s left" on stderr.
//
// The style of core/progress.h: on a terminal one line redrawn in place, otherwise plain log
// lines (one per finished run, and at most one every `log_interval_seconds` in between).
#include <chrono>
#include <string>
#include <vector>

#include "cohandle/export.h"

namespace cohandle {

/// What the progress line shows.
struct SweepStatus {
  int done = 0;      ///< finished runs (ok, failed, reused)
  int total = 0;
  int failed = 0;
  std::vector<std::string> running;  ///< folder names of the runs in progress
  double elapsed_seconds = 0;
  double seconds_left = -1;  ///< < 0: not known yet
};

/// "3/12 runs, 1 failed, running 003-1a2b3c4d 004-5e6f7a8b, 12.5 s, about 40 s left".
COHANDLE_EXPORT std::string format_sweep_status(const SweepStatus& status);

/// Time left: the runs not started and those running, at the mean duration of the runs that
/// finished (`durations`, seconds), shared among `jobs` workers; a running run counts only what
/// it has left of the mean. < 0 when no run has finished yet.
COHANDLE_EXPORT double estimate_seconds_left(const std::vector<double>& durations, int pending,
                                             const std::vector<double>& running_elapsed, int jobs);

class COHANDLE_EXPORT SweepProgress {
 public:
  SweepProgress(int total, bool quiet, double log_interval_seconds = 5.0);
  /// Redraws (terminal) or logs when the interval has passed; `event` forces a log line.
  void report(const SweepStatus& status, bool event);
  /// A line of its own (a run finished or failed), keeping the redrawn line below it.
  void message(const std::string& line);
  /// Ends the redrawn line.
  void finish(const SweepStatus& status);

 private:
  bool quiet_;
  bool tty_;
  double log_interval_;
  std::chrono::steady_clock::time_point last_;
  bool drawn_ = false;
};

}  // namespace cohandle
