#include <stdexcept>

#include <gtest/gtest.h>

#include "cohandle/plugin/plugin_host.h"

using namespace cohandle;

TEST(CallStage, returns_the_result) {
  EXPECT_EQ(call_stage("p", "s", [] { return 42; }), 42);
  int calls = 0;
  call_stage("p", "s", [&] { ++calls; });
  EXPECT_EQ(calls, 1);
}

TEST(CallStage, returns_a_reference_when_the_call_does) {
  int value = 1;
  int& ref = call_stage("p", "s", [&]() -> int& { return value; });
  EXPECT_EQ(&ref, &value);
}

TEST(CallStage, converts_std_exceptions_to_plugin_errors) {
  try {
    call_stage("my-plugin", "my-stage", []() -> int { throw std::out_of_range("index 7 out of range"); });
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "my-plugin");
    EXPECT_EQ(e.stage(), "my-stage");
    EXPECT_EQ(e.message(), "index 7 out of range");
    EXPECT_STREQ(e.what(), "plugin 'my-plugin', stage 'my-stage': index 7 out of range");
  }
}

TEST(CallStage, converts_numerical_errors_too) {
  EXPECT_THROW(call_stage("p", "s", [] { throw NumericalError("singular"); }), PluginError);
}

TEST(CallStage, converts_non_standard_exceptions) {
  try {
    call_stage("my-plugin", "my-stage", [] { throw 3; });
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.stage(), "my-stage");
    EXPECT_EQ(e.message(), "unknown exception");
  }
}

TEST(CallStage, passes_input_errors_through_unchanged) {
  try {
    call_stage("p", "s", [] { throw InputError("bad mesh", {"car.obj", 3, 4}, "stages.segment"); });
    FAIL() << "expected an InputError";
  } catch (const PluginError&) {
    FAIL() << "an InputError must not be converted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().file, "car.obj");
    EXPECT_EQ(e.where().line, 3);
    EXPECT_EQ(e.key_path(), "stages.segment");
  }
}

TEST(CallStage, passes_plugin_errors_through_unchanged) {
  try {
    call_stage("outer", "outer-stage", [] { throw PluginError("inner", "inner-stage", "nested"); });
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(e.plugin(), "inner");
    EXPECT_EQ(e.stage(), "inner-stage");
  }
}
