// guarded_call: results, errors, crashes and time limits, isolated and in process.
#include <chrono>
#include <csignal>
#include <stdexcept>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/plugin/guarded_call.h"

using cohandle::FaultPolicy;
using cohandle::guarded_call;
using cohandle::InputError;
using cohandle::PluginError;

namespace {

FaultPolicy isolated(double limit = 0) {
  FaultPolicy p;
  p.isolate = true;
  p.time_limit_seconds = limit;
  p.time_limit_key = "stages.cluster.time_limit";
  return p;
}

}  // namespace

TEST(GuardedCall, returns_the_result_in_process_and_isolated) {
  auto fn = [] { return nlohmann::json{{"clusters", 3}, {"ids", {0, 1, 2}}}; };
  EXPECT_EQ(guarded_call("p", "s", FaultPolicy{}, fn), fn());
  EXPECT_EQ(guarded_call("p", "s", isolated(), fn), fn());
}

TEST(GuardedCall, a_large_isolated_result_arrives_whole) {
  // Far more than a pipe's buffer: the parent must read while the child writes.
  nlohmann::json big = nlohmann::json::array();
  for (int i = 0; i < 200000; ++i) big.push_back(i * 0.5);
  const nlohmann::json back = guarded_call("p", "s", isolated(), [&] { return big; });
  EXPECT_EQ(back, big);
}

TEST(GuardedCall, input_errors_keep_their_place_across_the_process_boundary) {
  auto fn = []() -> nlohmann::json { throw InputError("bad value", {"p.yaml", 4, 7}, "stages.x"); };
  for (const FaultPolicy& policy : {FaultPolicy{}, isolated()}) {
    try {
      guarded_call("p", "s", policy, fn);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.message(), "bad value");
      EXPECT_EQ(e.where().file, "p.yaml");
      EXPECT_EQ(e.where().line, 4);
      EXPECT_EQ(e.where().column, 7);
      EXPECT_EQ(e.key_path(), "stages.x");
    }
  }
}

TEST(GuardedCall, other_exceptions_become_plugin_errors_naming_plugin_and_stage) {
  auto fn = []() -> nlohmann::json { throw std::runtime_error("index out of range"); };
  for (const FaultPolicy& policy : {FaultPolicy{}, isolated()}) {
    try {
      guarded_call("my-clusterer", "cluster", policy, fn);
      FAIL() << "no error";
    } catch (const PluginError& e) {
      EXPECT_EQ(e.plugin(), "my-clusterer");
      EXPECT_EQ(e.stage(), "cluster");
      EXPECT_NE(e.message().find("index out of range"), std::string::npos);
    }
  }
}

TEST(GuardedCall, an_isolated_crash_is_reported_and_the_caller_lives_on) {
  auto fn = []() -> nlohmann::json {
    std::raise(SIGSEGV);
    return nullptr;
  };
  try {
    guarded_call("my-clusterer", "cluster", isolated(), fn);
    FAIL() << "no error";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "my-clusterer");
    EXPECT_NE(e.message().find("crashed with SIGSEGV"), std::string::npos) << e.message();
  }
  // The process that asked is unharmed and can call again.
  EXPECT_EQ(guarded_call("p", "s", isolated(), [] { return nlohmann::json(1); }), 1);
}

TEST(GuardedCall, an_isolated_call_past_its_time_limit_is_stopped) {
  try {
    guarded_call("slow", "cluster", isolated(0.3), []() -> nlohmann::json {
      std::this_thread::sleep_for(std::chrono::seconds(30));
      return nullptr;
    });
    FAIL() << "no error";
  } catch (const PluginError& e) {
    EXPECT_NE(e.message().find("time limit of 0.3 s"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("stages.cluster.time_limit"), std::string::npos) << e.message();
  }
}

TEST(GuardedCall, an_isolated_exit_is_a_plugin_error) {
  try {
    guarded_call("p", "s", isolated(), []() -> nlohmann::json { std::_Exit(5); });
    FAIL() << "no error";
  } catch (const PluginError& e) {
    EXPECT_NE(e.message().find("exit code 5"), std::string::npos) << e.message();
  }
}

TEST(GuardedCallDeathTest, an_in_process_call_past_its_time_limit_ends_the_process_with_exit_3) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  FaultPolicy policy;
  policy.time_limit_seconds = 0.2;
  policy.time_limit_key = "stages.segment.time_limit";
  EXPECT_EXIT(guarded_call("slow", "segment", policy,
                           []() -> nlohmann::json {
                             std::this_thread::sleep_for(std::chrono::seconds(30));
                             return nullptr;
                           }),
              ::testing::ExitedWithCode(3), "time limit of 0.2 s \\(stages.segment.time_limit\\)");
}
