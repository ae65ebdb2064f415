#include <gtest/gtest.h>

#include "cohandle/sweep/sweep_progress.h"

using namespace cohandle;

TEST(SweepProgress, status_line_names_counts_running_runs_and_time_left) {
  SweepStatus s;
  s.done = 3;
  s.total = 12;
  s.failed = 1;
  s.running = {"003-1a2b3c4d", "004-5e6f7a8b"};
  s.elapsed_seconds = 12.54;
  s.seconds_left = 40;
  EXPECT_EQ(format_sweep_status(s), "3/12 runs, 1 failed, running 003-1a2b3c4d 004-5e6f7a8b, 12.5 s, about 40.0 s left");
  s.running = {"000-a", "001-b", "002-c", "003-d", "004-e", "005-f"};
  EXPECT_EQ(format_sweep_status(s), "3/12 runs, 1 failed, running 000-a 001-b 002-c 003-d +2 more, 12.5 s, about 40.0 s left");
  s.seconds_left = -1;
  s.failed = 0;
  s.running.clear();
  EXPECT_EQ(format_sweep_status(s), "3/12 runs, 12.5 s, time left not known yet");
  s.done = 12;
  s.elapsed_seconds = 125;
  EXPECT_EQ(format_sweep_status(s), "12/12 runs, 2 min 05 s");
}

TEST(SweepProgress, estimate_shares_the_remaining_work_among_the_jobs) {
  EXPECT_LT(estimate_seconds_left({}, 5, {}, 2), 0);  // nothing finished: not known
  // Mean 2 s; 4 pending, two running for 0.5 s and 3 s: 8 + 1.5 + 0 = 9.5 s of work on 2 jobs.
  EXPECT_DOUBLE_EQ(estimate_seconds_left({1.0, 3.0}, 4, {0.5, 3.0}, 2), 4.75);
  // One run left on four jobs is not sped up.
  EXPECT_DOUBLE_EQ(estimate_seconds_left({2.0}, 1, {}, 4), 2.0);
  EXPECT_DOUBLE_EQ(estimate_seconds_left({2.0}, 0, {}, 4), 0.0);
}
