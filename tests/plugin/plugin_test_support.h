#pragma once
// Shared helpers for the plugin tests: fixture locations, a scratch folder, an environment guard.
#include <cstdlib>
#include <optional>
#include <string>

#include <stdlib.h>

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "cohandle/model/collection.h"
#include "support/build_paths.h"

namespace cohandle::test {

/// The folder holding the one fixture library of `name` (see tests/plugin/CMakeLists.txt).
inline std::string fixture_dir(const std::string& name) { return std::string(COHANDLE_TEST_PLUGIN_DIR) + "/" + name; }
inline std::string fixture_library(const std::string& name) { return fixture_dir(name) + "/lib" + name + ".so"; }

/// A fresh folder, removed with everything in it at the end of the scope.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "cohandle-plugin-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::runtime_error("mkdtemp failed for " + pattern);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

/// Sets (or unsets, for nullopt) an environment variable for the scope and restores it after.
class EnvGuard {
 public:
  EnvGuard(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) ::setenv(name, value->c_str(), 1);
    else ::unsetenv(name);
  }
  ~EnvGuard() {
    if (old_) ::setenv(name_, old_->c_str(), 1);
    else ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

/// Two shapes of two triangles each; `labels` (if given) label both faces of every shape.
inline Collection two_square_collection(const std::vector<std::string>& labels = {}) {
  Collection c;
  c.category = "test";
  for (const char* id : {"a", "b"}) {
    Shape s;
    s.id = id;
    s.source = std::string("generated:") + id;
    s.mesh.V.resize(4, 3);
    s.mesh.V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
    s.mesh.F.resize(2, 3);
    s.mesh.F << 0, 1, 2, 0, 2, 3;
    s.mesh.labels = labels;
    c.shapes.push_back(s);
  }
  return c;
}

}  // namespace cohandle::test
