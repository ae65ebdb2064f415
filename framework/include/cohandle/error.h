#pragma once
// The typed errors that cross the framework's boundaries.
//
// InputError     something the user gave us is wrong (file, YAML key, mesh, CLI value);
//                exit code 2.
// PluginError    a plugin failed to load, had the wrong ABI, or threw while running;
//                exit code 3.
// NumericalError a computation could not produce a meaningful result from valid input
//                (for example a singular system); exit code 1.
//
// Inside the framework, invariants are asserts; these are only for the boundaries.
#include <stdexcept>
#include <string>

#include "cohandle/export.h"

namespace cohandle {

class COHANDLE_EXPORT Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  ~Error() override;
};

/// Where in an input the problem is. `line` and `column` are 1-based; 0 means unknown.
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
};

class COHANDLE_EXPORT InputError : public Error {
 public:
  /// `message` says what is wrong and how to fix it; `key_path` is the dotted YAML key path
  /// (e.g. "stages.abstract.params.coverage") when the problem is in a pipeline, else empty.
  InputError(const std::string& message, SourceLocation where = {}, std::string key_path = {});
  ~InputError() override;

  const SourceLocation& where() const { return where_; }
  const std::string& key_path() const { return key_path_; }
  const std::string& message() const { return message_; }

 protected:
  /// For errors that format their own text (several diagnostics at once): `what` is used as is.
  struct Preformatted {};
  InputError(Preformatted, const std::string& what, SourceLocation where);

 private:
  SourceLocation where_;
  std::string key_path_;
  std::string message_;
};

class COHANDLE_EXPORT PluginError : public Error {
 public:
  /// `plugin` is the plugin's name (or library path when the name is unknown), `stage` the
  /// stage name (may be empty when the failure is about the whole library).
  PluginError(std::string plugin, std::string stage, const std::string& message);
  ~PluginError() override;

  const std::string& plugin() const { return plugin_; }
  const std::string& stage() const { return stage_; }
  const std::string& message() const { return message_; }

 private:
  std::string plugin_;
  std::string stage_;
  std::string message_;
};

class COHANDLE_EXPORT NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& message);
  ~NumericalError() override;
};

/// "FILE:LINE:COL: " / "FILE:LINE: " / "FILE: " / "" depending on what is known.
COHANDLE_EXPORT std::string format_location(const SourceLocation& where);

}  // namespace cohandle
