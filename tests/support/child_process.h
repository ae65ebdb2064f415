#pragma once
// Helpers for tests that run the cohandle command, or a test body, in a child process: start it
// with its own folder, environment and output files, then wait for it with a time limit, or kill
// it at a chosen moment.
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "build_paths.h"

namespace cohandle::test {

/// How start_cohandle sets up the child.
struct ChildSetup {
  std::filesystem::path cwd = ".";                            ///< folder it runs in
  std::vector<std::pair<std::string, std::string>> env;       ///< variables set in the child only
  std::string stdout_path;                                    ///< file for standard output; empty: /dev/null
  std::string stderr_path;                                    ///< file for standard error; empty: /dev/null
};

/// How a child ended.
struct ChildStatus {
  bool exited = false;     ///< it returned from main or called exit
  int exit_code = -1;      ///< when exited
  int signal = 0;          ///< the signal that ended it, 0 when none
  bool timed_out = false;  ///< still running at the time limit, then killed
};

/// Starts the built cohandle command (COHANDLE_EXE) with `args`, standard input from /dev/null.
/// Returns the child's process id.
inline pid_t start_cohandle(const std::vector<std::string>& args, const ChildSetup& setup) {
  std::vector<std::string> words;
  words.push_back(COHANDLE_EXE);
  words.insert(words.end(), args.begin(), args.end());
  const pid_t pid = fork();
  if (pid != 0) return pid;
  // In the child: only async-signal-safe work from here on would be strictly required; the
  // tests are single-threaded at this point, so plain calls are fine.
  if (chdir(setup.cwd.c_str()) != 0) _exit(126);
  for (const auto& [name, value] : setup.env) setenv(name.c_str(), value.c_str(), 1);
  const int in = open("/dev/null", O_RDONLY);
  const int out = open(setup.stdout_path.empty() ? "/dev/null" : setup.stdout_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  const int err = open(setup.stderr_path.empty() ? "/dev/null" : setup.stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (in < 0 || out < 0 || err < 0) _exit(126);
  dup2(in, 0);
  dup2(out, 1);
  dup2(err, 2);
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  _exit(127);
}

/// Waits for child `pid` at most `limit`; a child still running then is killed with SIGKILL and
/// reported as timed out.
inline ChildStatus wait_for_child(pid_t pid, std::chrono::milliseconds limit) {
  ChildStatus s;
  const auto deadline = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) != pid) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      s.timed_out = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  s.exited = WIFEXITED(status);
  s.exit_code = s.exited ? WEXITSTATUS(status) : -1;
  s.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  return s;
}

/// Lets child `pid` run for `delay`, then kills it with SIGKILL; true when it was still running
/// at that moment.
inline bool kill_child_after(pid_t pid, std::chrono::milliseconds delay) {
  std::this_thread::sleep_for(delay);
  const bool running = waitpid(pid, nullptr, WNOHANG) == 0;
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return running;
}

}  // namespace cohandle::test
