#include <atomic>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "cohandle/core/parallel.h"

using namespace cohandle;

TEST(ParallelFor, visits_every_index_once) {
  for (int threads : {1, 2, 7}) {
    std::vector<int> hits(1000, 0);
    parallel_for(hits.size(), threads, [&](std::size_t i) { hits[i] += 1; });
    for (int h : hits) EXPECT_EQ(h, 1);
  }
}

TEST(ParallelFor, rethrows_lowest_failing_index_on_one_thread) {
  try {
    parallel_for(10, 1, [](std::size_t i) {
      if (i >= 3) throw std::runtime_error("item " + std::to_string(i));
    });
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 3");
  }
}

TEST(ParallelFor, rethrows_on_many_threads) {
  EXPECT_THROW(parallel_for(100, 4, [](std::size_t i) {
                 if (i == 50) throw std::runtime_error("boom");
               }),
               std::runtime_error);
}

TEST(ParallelFor, zero_items_is_a_no_op) {
  parallel_for(0, 4, [](std::size_t) { FAIL(); });
}
