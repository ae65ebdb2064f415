// The run's fault policy end to end (docs/reliability.md, "Plugin faults"): a plugin stage that
// throws, crashes, hangs, exits or returns malformed values is reported with its plugin and
// stage, exit code 3, and nothing is left behind; --isolate keeps the results of a healthy run.
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

const std::string kFaulty = std::string(COHANDLE_TEST_PLUGIN_DIR) + "/faulty";

std::string pipeline(const std::string& segment, const std::string& abstract = "") {
  std::string text = "version: 1\nname: f\ncollection: { generate: cars, count: 3 }\nstages:\n  segment: " + segment + "\n";
  if (!abstract.empty()) text += "  abstract: " + abstract + "\n";
  return text + "output: { segments: false }\n";
}

// Runs the pipeline with the faulty plugin on the search path; expects exit 3, every message,
// and an untouched folder.
void expect_fault(const std::string& text, const std::string& flags, const std::vector<std::string>& messages) {
  TempDir dir;
  write_file(dir / "p.yaml", text);
  const auto r = run_cohandle("--plugin-path '" + kFaulty + "' run p.yaml --quiet --no-cache --out out " + flags,
                              dir.path().string());
  EXPECT_EQ(r.exit_code, 3) << r.err;
  for (const std::string& m : messages) EXPECT_NE(r.err.find(m), std::string::npos) << "missing '" << m << "' in:\n" << r.err;
  std::vector<std::string> left;
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    if (entry.path().filename() != "p.yaml") left.push_back(entry.path().filename().string());
  }
  EXPECT_TRUE(left.empty()) << ::testing::PrintToString(left);
}

}  // namespace

TEST(FaultPolicy, an_isolated_crash_is_reported_with_plugin_and_stage) {
  expect_fault(pipeline("{ plugin: faulty-segmenter, params: { fault: crash } }"), "--isolate",
               {"plugin 'test-faulty', stage 'faulty-segmenter'", "crashed with SIGSEGV", "only its child process"});
}

TEST(FaultPolicy, an_isolated_hang_is_stopped_at_the_time_limit) {
  expect_fault(pipeline("{ plugin: faulty-segmenter, params: { fault: hang }, time_limit: 1 }"), "--isolate",
               {"stage 'faulty-segmenter'", "time limit of 1 s (stages.segment.time_limit)"});
}

TEST(FaultPolicy, a_hang_in_process_ends_the_run_at_the_time_limit_and_removes_its_folder) {
  expect_fault(pipeline("{ plugin: faulty-segmenter, params: { fault: hang }, time_limit: 1 }"), "",
               {"plugin 'test-faulty', stage 'faulty-segmenter': took longer than its time limit of 1 s"});
}

TEST(FaultPolicy, a_throwing_stage_is_reported_in_process_and_isolated) {
  for (const char* flags : {"", "--isolate"}) {
    SCOPED_TRACE(flags);
    expect_fault(pipeline("{ plugin: faulty-segmenter, params: { fault: throw } }"), flags,
                 {"plugin 'test-faulty', stage 'faulty-segmenter'", "failed on purpose"});
  }
}

TEST(FaultPolicy, an_isolated_exit_is_reported) {
  expect_fault(pipeline("{ plugin: faulty-segmenter, params: { fault: exit } }"), "--isolate",
               {"stage 'faulty-segmenter'", "exit code 9"});
}

TEST(FaultPolicy, malformed_and_non_finite_results_are_reported_in_process_and_isolated) {
  for (const char* flags : {"", "--isolate"}) {
    SCOPED_TRACE(flags);
    expect_fault(pipeline("{ plugin: faulty-segmenter, params: { fault: bad-index } }"), flags,
                 {"test-faulty", "malformed segmentation", "segment index 7"});
    expect_fault(pipeline("{ plugin: given-labels }", "{ plugin: faulty-abstractor, params: { fault: nan } }"), flags,
                 {"test-faulty", "non-finite"});
  }
}

TEST(FaultPolicy, an_isolated_run_gives_the_results_of_an_ordinary_one) {
  TempDir dir;
  write_file(dir / "p.yaml",
             "version: 1\nname: iso\ncollection: { generate: cars, count: 4, density: 0.5 }\n"
             "stages:\n  segment: { plugin: given-labels }\n  abstract: { plugin: primitive-fit }\n"
             "  cluster: { plugin: constrained-mean-shift }\n  propagate: { plugin: lp }\n  deform: { plugin: arap }\n"
             "tasks:\n  - edit: { shape: car-01, handle: \"wheel-front-left:radial\", set: { r: \"+10%\" } }\n"
             "output: { segments: false }\n");
  const auto plain = run_cohandle("run p.yaml --quiet --no-cache --threads 2 --out plain", dir.path().string());
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  const auto isolated = run_cohandle("run p.yaml --quiet --no-cache --threads 2 --isolate --out iso", dir.path().string());
  ASSERT_EQ(isolated.exit_code, 0) << isolated.err;
  for (const char* file : {"segmentation.json", "clustering.json", "handles.json", "edits/0-car-01/deformed.obj"}) {
    EXPECT_EQ(read_file(dir / (std::string("plain/") + file)), read_file(dir / (std::string("iso/") + file))) << file;
  }
}
