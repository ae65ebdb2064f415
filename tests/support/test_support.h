#pragma once
// Helpers for tests: temporary folders, files, and running the cohandle command.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "build_paths.h"

namespace cohandle::test {

/// A fresh folder under the system temp dir, removed with its content on destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "cohandle-test-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

/// Runs `command` (a shell command line) from `cwd`, capturing its output and exit code.
inline CommandResult run_command(const std::string& command, const std::string& cwd = ".") {
  TempDir capture;
  // Commands run with no stage cache unless the test names one (--cache DIR, or the variable
  // set around the call): a test never writes into the user's ~/.cache.
  std::string line = "cd '" + cwd + "' && export COHANDLE_CACHE_DIR=\"${COHANDLE_CACHE_DIR:-off}\" && " + command +
                     " >'" + (capture / "out") + "' 2>'" + (capture / "err") + "' </dev/null";
  int status = std::system(line.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(capture / "out");
  r.err = read_file(capture / "err");
  return r;
}

/// Runs the built cohandle command with `args` (a shell-quoted string), from `cwd`.
inline CommandResult run_cohandle(const std::string& args, const std::string& cwd = ".") {
  return run_command("'" + std::string(COHANDLE_EXE) + "' " + args, cwd);
}

}  // namespace cohandle::test
