// `cmake --install` of this build into a scratch prefix: the SDK headers and nothing internal,
// the CMake package, and a command that finds the installed plugins with an empty environment.
#include <filesystem>
#include <memory>
#include <set>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "sdk/sdk_test_support.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using cohandle::test::cohandle_includes;
using cohandle::test::CommandResult;
using cohandle::test::run_command;
using cohandle::test::sdk_headers;
using cohandle::test::TempDir;

namespace {

class InstallLayout : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = std::make_unique<TempDir>();
    prefix_ = (root_->path() / "prefix").string();
    // cmake --install rewrites the build tree's install_manifest.txt; keep what a real
    // installation wrote there (these tests run serially, tests/CMakeLists.txt).
    const fs::path manifest = fs::path(COHANDLE_BINARY_DIR) / "install_manifest.txt";
    const bool had_manifest = fs::exists(manifest);
    const std::string saved = had_manifest ? cohandle::test::read_file(manifest.string()) : std::string();
    install_ = run_command("'" COHANDLE_CMAKE_COMMAND "' --install '" + std::string(COHANDLE_BINARY_DIR) + "' --prefix '" + prefix_ + "'");
    std::error_code ec;
    if (had_manifest) {
      cohandle::test::write_file(manifest.string(), saved);
    } else {
      fs::remove(manifest, ec);
    }
  }
  static void TearDownTestSuite() { root_.reset(); }

  void SetUp() override { ASSERT_EQ(install_.exit_code, 0) << install_.out << install_.err; }

  static fs::path prefix() { return prefix_; }
  static fs::path include_dir() { return prefix() / COHANDLE_INSTALL_INCLUDEDIR / "cohandle"; }
  static std::string installed_exe() { return (prefix() / COHANDLE_INSTALL_BINDIR / "cohandle").string(); }

  /// Runs the installed command with nothing in its environment.
  static CommandResult run_installed(const std::string& args) {
    return run_command("env -i '" + installed_exe() + "' " + args, root_->path().string());
  }

 private:
  static std::unique_ptr<TempDir> root_;
  static std::string prefix_;
  static CommandResult install_;
};

std::unique_ptr<TempDir> InstallLayout::root_;
std::string InstallLayout::prefix_;
CommandResult InstallLayout::install_;

std::set<std::string> shipped_plugin_files() {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(COHANDLE_BUILD_PLUGIN_DIR)) {
    if (entry.path().extension() == ".so") names.insert(entry.path().filename().string());
  }
  return names;
}

}  // namespace

TEST_F(InstallLayout, installs_exactly_the_sdk_headers) {
  std::set<std::string> installed;
  for (const auto& entry : fs::recursive_directory_iterator(include_dir())) {
    if (entry.is_regular_file()) installed.insert(fs::relative(entry.path(), include_dir()).generic_string());
  }
  EXPECT_EQ(installed, sdk_headers());
  EXPECT_FALSE(fs::exists(include_dir() / "plugin/plugin_host.h"));
  EXPECT_FALSE(fs::exists(include_dir() / "pipeline"));
  EXPECT_FALSE(fs::exists(include_dir() / "learn"));
}

TEST_F(InstallLayout, installed_headers_include_only_installed_headers) {
  for (const auto& entry : fs::recursive_directory_iterator(include_dir())) {
    if (!entry.is_regular_file()) continue;
    for (const std::string& inc : cohandle_includes(entry.path().string())) {
      EXPECT_TRUE(fs::is_regular_file(include_dir() / inc)) << entry.path() << " includes cohandle/" << inc;
    }
  }
}

TEST_F(InstallLayout, installs_the_cmake_package_library_and_command) {
  const fs::path package = prefix() / COHANDLE_INSTALL_LIBDIR / "cmake/cohandle";
  for (const char* f : {"cohandleConfig.cmake", "cohandleConfigVersion.cmake", "cohandleTargets.cmake",
                        "cohandle_plugin.cmake"}) {
    EXPECT_TRUE(fs::is_regular_file(package / f)) << f;
  }
  const std::string targets = cohandle::test::read_file((package / "cohandleTargets.cmake").string());
  EXPECT_NE(targets.find("add_library(cohandle::core SHARED IMPORTED)"), std::string::npos);
  EXPECT_NE(targets.find("add_executable(cohandle::cohandle IMPORTED)"), std::string::npos);
  const std::string config = cohandle::test::read_file((package / "cohandleConfig.cmake").string());
  EXPECT_NE(config.find("find_dependency(Eigen3"), std::string::npos);
  EXPECT_NE(config.find("find_dependency(nlohmann_json"), std::string::npos);
  EXPECT_TRUE(fs::exists(prefix() / COHANDLE_INSTALL_LIBDIR / "libcohandle.so"));
  EXPECT_TRUE(fs::is_regular_file(installed_exe()));
}

TEST_F(InstallLayout, version_file_accepts_the_same_major_only) {
  const fs::path version_file = prefix() / COHANDLE_INSTALL_LIBDIR / "cmake/cohandle/cohandleConfigVersion.cmake";
  TempDir dir;
  // What find_package(cohandle <requested>) asks the version file.
  auto compatible = [&](const std::string& requested) {
    const std::string script = dir / ("check-" + requested + ".cmake");
    cohandle::test::write_file(script, "set(PACKAGE_FIND_VERSION " + requested +
                                           ")\nstring(REPLACE \".\" \";\" parts ${PACKAGE_FIND_VERSION})\n"
                                           "list(GET parts 0 PACKAGE_FIND_VERSION_MAJOR)\n"
                                           "set(PACKAGE_FIND_VERSION_COUNT 2)\n"
                                           "include(\"" + version_file.string() + "\")\n"
                                           "message(STATUS \"compatible=${PACKAGE_VERSION_COMPATIBLE}\")\n");
    CommandResult r = run_command("'" COHANDLE_CMAKE_COMMAND "' -P '" + script + "'");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out.find("compatible=TRUE") != std::string::npos;
  };
  const std::string version = COHANDLE_PROJECT_VERSION;
  const int major = std::stoi(version.substr(0, version.find('.')));
  EXPECT_TRUE(compatible(version));
  EXPECT_TRUE(compatible(std::to_string(major) + ".0"));
  EXPECT_FALSE(compatible(std::to_string(major + 1) + ".0"));
  EXPECT_FALSE(compatible(std::to_string(major) + ".999"));
}

TEST_F(InstallLayout, installed_command_lists_the_installed_plugins_with_an_empty_environment) {
  CommandResult r = run_installed("plugins list --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json list = nlohmann::json::parse(r.out);
  EXPECT_TRUE(list["broken"].empty()) << list["broken"].dump(2);
  const fs::path plugin_dir = prefix() / COHANDLE_PLUGIN_SUBDIR;
  std::set<std::string> listed;
  for (const auto& p : list["plugins"]) {
    const fs::path library = p["library"].get<std::string>();
    if (fs::equivalent(library.parent_path(), plugin_dir)) listed.insert(library.filename().string());
  }
  const std::set<std::string> shipped = shipped_plugin_files();
  EXPECT_FALSE(shipped.empty());
  EXPECT_EQ(listed, shipped) << "every shipped plugin is found in " << plugin_dir;
}

TEST_F(InstallLayout, installed_command_runs_a_pipeline_with_the_installed_plugins) {
  TempDir dir;
  cohandle::test::write_file(dir / "p.yaml",
                             "version: 1\ncollection: { generate: cars, count: 2, seed: 3 }\n"
                             "stages:\n  segment: { plugin: given-labels }\noutput: { segments: false }\n");
  CommandResult r = run_installed("run '" + (dir / "p.yaml") + "' --quiet --out '" + (dir / "out") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "out/results.json"));
}
