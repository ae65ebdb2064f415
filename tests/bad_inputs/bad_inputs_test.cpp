// The bad-input catalogue: every folder under tests/bad_inputs/cases/ is one fault (a broken
// pipeline, mesh, label file, sweep or collection) with the command to run on it and what that
// command must do. Each case runs the built `cohandle` in a fresh copy of its folder and must
// exit with the expected code, print every expected message on standard error, neither crash
// (no signal) nor hang (a time limit), and leave the folder as it found it: no output folder,
// no temporary folder, nothing half written. docs/reliability.md describes the format.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "support/child_process.h"
#include "support/test_support.h"
#include "support/build_paths.h"

namespace fs = std::filesystem;
using cohandle::test::read_file;
using cohandle::test::TempDir;

namespace {

const fs::path kCases = fs::path(COHANDLE_SOURCE_DIR) / "tests" / "bad_inputs" / "cases";
constexpr int kTimeLimitSeconds = 120;

// The `expect` file of a case: `key: value` lines, `#` comments.
struct Expectation {
  std::string fault;                 ///< what is wrong with the input
  std::vector<std::string> args;     ///< cohandle's arguments, split at spaces
  int exit_code = -1;                ///< the exit code it must return
  std::vector<std::string> stderr_has;  ///< substrings that must all appear on standard error
  std::vector<std::string> stderr_lacks;  ///< substrings that must not appear
  std::set<std::string> leaves;      ///< entries the command may create in the folder
  std::vector<std::string> produces;  ///< files that must exist afterwards (a run that copes)
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

Expectation read_expectation(const fs::path& file) {
  Expectation x;
  std::istringstream in(read_file(file.string()));
  int line_number = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_number;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) {
      ADD_FAILURE() << file << ":" << line_number << ": expected 'key: value'";
      continue;
    }
    const std::string key = trim(line.substr(0, colon)), value = trim(line.substr(colon + 1));
    if (key == "fault") {
      x.fault = value;
    } else if (key == "args") {
      std::istringstream words(value);
      for (std::string w; words >> w;) x.args.push_back(w);
    } else if (key == "exit") {
      x.exit_code = std::stoi(value);
    } else if (key == "stderr") {
      x.stderr_has.push_back(value);
    } else if (key == "stderr-lacks") {
      x.stderr_lacks.push_back(value);
    } else if (key == "leaves") {
      x.leaves.insert(value);
    } else if (key == "produces") {
      x.produces.push_back(value);
    } else {
      ADD_FAILURE() << file << ":" << line_number << ": unknown key '" << key << "'";
    }
  }
  return x;
}

std::vector<std::string> case_names() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(kCases, ec)) {
    if (entry.is_directory()) names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::set<std::string> entries_of(const fs::path& folder) {
  std::set<std::string> names;
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    names.insert(fs::relative(entry.path(), folder).string());
  }
  return names;
}

// Runs cohandle with `args` in `cwd`, standard input closed, caches kept inside `scratch`.
struct Outcome {
  cohandle::test::ChildStatus status;
  std::string err;
};

Outcome run(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& scratch) {
  cohandle::test::ChildSetup setup;
  setup.cwd = cwd;
  setup.env = {{"XDG_CACHE_HOME", (scratch / "xdg-cache").string()}, {"COHANDLE_CACHE_DIR", (scratch / "cache").string()}};
  setup.stdout_path = (scratch / "stdout").string();
  setup.stderr_path = (scratch / "stderr").string();
  Outcome o;
  o.status = cohandle::test::wait_for_child(cohandle::test::start_cohandle(args, setup), std::chrono::seconds(kTimeLimitSeconds));
  o.err = read_file(setup.stderr_path);
  return o;
}

class BadInput : public ::testing::TestWithParam<std::string> {};

TEST_P(BadInput, fails_cleanly) {
  const fs::path source = kCases / GetParam();
  ASSERT_TRUE(fs::exists(source / "expect")) << source << " has no expect file";
  const Expectation x = read_expectation(source / "expect");
  ASSERT_FALSE(x.fault.empty()) << "expect needs a 'fault:' line";
  ASSERT_FALSE(x.args.empty()) << "expect needs an 'args:' line";
  ASSERT_GE(x.exit_code, 0) << "expect needs an 'exit:' line";

  TempDir dir;
  const fs::path work = dir.path() / "case", scratch = dir.path() / "scratch";
  fs::create_directories(scratch);
  fs::copy(source, work, fs::copy_options::recursive);
  fs::remove(work / "expect");
  const std::set<std::string> before = entries_of(work);

  const Outcome o = run(x.args, work, scratch);
  SCOPED_TRACE("fault: " + x.fault);
  ASSERT_FALSE(o.status.timed_out) << "hung: still running after " << kTimeLimitSeconds << " s";
  ASSERT_EQ(o.status.signal, 0) << "crashed with signal " << o.status.signal << " (" << strsignal(o.status.signal) << ")\n" << o.err;
  EXPECT_EQ(o.status.exit_code, x.exit_code) << o.err;
  for (const std::string& s : x.stderr_has) EXPECT_NE(o.err.find(s), std::string::npos) << "missing '" << s << "' in:\n" << o.err;
  for (const std::string& s : x.stderr_lacks) EXPECT_EQ(o.err.find(s), std::string::npos) << "unexpected '" << s << "' in:\n" << o.err;

  for (const std::string& f : x.produces) EXPECT_TRUE(fs::is_regular_file(work / f)) << "did not write " << f;

  std::vector<std::string> left;
  for (const std::string& name : entries_of(work)) {
    if (before.count(name) != 0) continue;
    const std::string top = fs::path(name).begin()->string();
    if (x.leaves.count(top) != 0) continue;
    left.push_back(name);
  }
  EXPECT_TRUE(left.empty()) << "left behind: " << ::testing::PrintToString(left);
}

INSTANTIATE_TEST_SUITE_P(Catalogue, BadInput, ::testing::ValuesIn(case_names()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param;
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(BadInputCatalogue, has_at_least_forty_distinct_cases) {
  const std::vector<std::string> names = case_names();
  EXPECT_GE(names.size(), 40u);
  std::set<std::string> faults;
  for (const std::string& name : names) {
    const Expectation x = read_expectation(kCases / name / "expect");
    EXPECT_TRUE(faults.insert(x.fault).second) << name << " repeats the fault '" << x.fault << "'";
  }
}

}  // namespace
