// Replays the fuzz targets' seed corpora and minimised reproducers (fuzz/corpus/<target>/,
// fuzz/crashes/<target>/) through the same target bodies the fuzzers run (fuzz/fuzz_targets.h),
// each input in a child process: a crash, an abort (a finding) or a hang fails the test with the
// file's name. This keeps every fixed finding fixed in the ordinary build.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "../../fuzz/fuzz_targets.h"
#include "support/child_process.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;

namespace {

const fs::path kFuzz = fs::path(COHANDLE_SOURCE_DIR) / "fuzz";

std::vector<fs::path> inputs_of(const std::string& target) {
  std::vector<fs::path> files;
  for (const char* folder : {"corpus", "crashes"}) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(kFuzz / folder / target, ec)) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

class FuzzRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzRegression, replays_every_input_without_a_finding) {
  const std::string target = GetParam();
  const std::vector<fs::path> files = inputs_of(target);
  ASSERT_FALSE(files.empty()) << "no seed corpus in fuzz/corpus/" << target;
  if (target == "pipeline" || target == "sweep") cohandle::fuzz::host(COHANDLE_BUILD_PLUGIN_DIR);  // scan before forking
  // The editor target learns its collection once, here, instead of once in every child.
  if (target == "editor_api") cohandle::fuzz::editor_api(COHANDLE_BUILD_PLUGIN_DIR, nullptr, 0);
  for (const fs::path& file : files) {
    const std::string bytes = cohandle::test::read_file(file.string());
    const pid_t pid = fork();
    if (pid == 0) {
      cohandle::fuzz::run_target(target, COHANDLE_BUILD_PLUGIN_DIR, reinterpret_cast<const std::uint8_t*>(bytes.data()),
                                 bytes.size());
      _exit(0);
    }
    const cohandle::test::ChildStatus status = cohandle::test::wait_for_child(pid, std::chrono::seconds(60));
    EXPECT_FALSE(status.timed_out) << file << " hung";
    EXPECT_TRUE(status.exited && status.exit_code == 0)
        << file << ": " << (status.signal != 0 ? "killed by signal " + std::to_string(status.signal) : "exit code " + std::to_string(status.exit_code));
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzRegression, ::testing::ValuesIn(cohandle::fuzz::target_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) { return info.param; });

}  // namespace
