#include <filesystem>

#include <gtest/gtest.h>

#include "cohandle/plugin/plugin_host.h"
#include "plugin/plugin_test_support.h"
#include "support/build_paths.h"

using namespace cohandle;

namespace {

bool same_folder(const std::string& a, const std::string& b) {
  std::error_code ec;
  return std::filesystem::equivalent(a, b, ec);
}

}  // namespace

TEST(PluginSearchPath, orders_cli_then_environment_then_default_folders) {
  test::EnvGuard env("COHANDLE_PLUGIN_PATH", std::string("/nonexistent/c::/nonexistent/d:"));
  std::vector<std::string> path = plugin_search_path({"/nonexistent/a", "/nonexistent/b"});
  ASSERT_EQ(path.size(), 6u);
  EXPECT_EQ(path[0], "/nonexistent/a");
  EXPECT_EQ(path[1], "/nonexistent/b");
  EXPECT_EQ(path[2], "/nonexistent/c");
  EXPECT_EQ(path[3], "/nonexistent/d");
  // The test executable lives in build/bin, so "next to the executable" is the build plugin folder.
  EXPECT_TRUE(same_folder(path[4], COHANDLE_BUILD_PLUGIN_DIR)) << path[4];
  EXPECT_NE(path[5].find("cohandle/plugins"), std::string::npos) << path[5];
}

TEST(PluginSearchPath, without_environment_starts_with_the_executable_folder) {
  test::EnvGuard env("COHANDLE_PLUGIN_PATH", std::nullopt);
  std::vector<std::string> path = plugin_search_path({});
  ASSERT_EQ(path.size(), 2u);
  EXPECT_TRUE(same_folder(path[0], COHANDLE_BUILD_PLUGIN_DIR)) << path[0];
}

TEST(PluginSearchPath, removes_duplicates_keeping_the_first) {
  test::EnvGuard env("COHANDLE_PLUGIN_PATH", std::string("/nonexistent/a/:") + COHANDLE_BUILD_PLUGIN_DIR);
  std::vector<std::string> path =
      plugin_search_path({"/nonexistent/a", "/nonexistent/b/../a", "/nonexistent/b", "/nonexistent/b"});
  ASSERT_EQ(path.size(), 4u);
  EXPECT_EQ(path[0], "/nonexistent/a");
  EXPECT_EQ(path[1], "/nonexistent/b");
  EXPECT_EQ(path[2], COHANDLE_BUILD_PLUGIN_DIR);
}
