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
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "support/test_support.h"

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

struct Outcome {
  bool exited = false;
  int exit_code = -1;
  int signal = 0;
  bool timed_out = false;
  std::string err;
};

// Runs cohandle with `args` in `cwd`, standard input closed, caches kept inside `scratch`.
Outcome run(const std::vector<std::string>& args, const fs::path& cwd, const fs::path& scratch) {
  const std::string err_path = (scratch / "stderr").string(), out_path = (scratch / "stdout").string();
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(cwd.c_str()) != 0) _exit(126);
    setenv("XDG_CACHE_HOME", (scratch / "xdg-cache").c_str(), 1);
    setenv("COHANDLE_CACHE_DIR", (scratch / "cache").c_str(), 1);
    const int in = open("/dev/null", O_RDONLY);
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0) _exit(126);
    dup2(in, 0);
    dup2(out, 1);
    dup2(err, 2);
    std::vector<char*> argv;
    std::string exe = COHANDLE_EXE;
    argv.push_back(exe.data());
    std::vector<std::string> copies = args;
    for (std::string& a : copies) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  Outcome o;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(kTimeLimitSeconds);
  int status = 0;
  while (true) {
    const pid_t done = waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      o.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  o.exited = WIFEXITED(status);
  o.exit_code = o.exited ? WEXITSTATUS(status) : -1;
  o.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  o.err = read_file(err_path);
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
  ASSERT_FALSE(o.timed_out) << "hung: still running after " << kTimeLimitSeconds << " s";
  ASSERT_EQ(o.signal, 0) << "crashed with signal " << o.signal << " (" << strsignal(o.signal) << ")\n" << o.err;
  EXPECT_EQ(o.exit_code, x.exit_code) << o.err;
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
