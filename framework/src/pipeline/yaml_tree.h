#pragma once
// YamlTree: a YAML document as JSON, remembering where each key and value came from.
//
// Internal to the pipeline module: validation runs over the JSON value and reports problems at
// the locations kept here, so that errors point at file:line:col and show the line.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/pipeline/diagnostics.h"

namespace cohandle::detail {

class YamlTree {
 public:
  /// Parses `text` (the content of `file`). Syntax errors and duplicate keys become diagnostics.
  YamlTree(const std::string& file, const std::string& text);

  /// Applies "key.path=value" (value parsed as YAML); list elements are addressed as "tasks[0]".
  /// A malformed override becomes a diagnostic.
  void apply_override(const std::string& assignment);

  nlohmann::json& root() { return root_; }
  const nlohmann::json& root() const { return root_; }

  /// Records a problem at `key_path` (the value's location, or the key's with `at_key`).
  void error(const std::string& key_path, const std::string& message, bool at_key = false);
  std::vector<Diagnostic>& diagnostics() { return diagnostics_; }

  /// Where the value at `key_path` is (the closest enclosing key's place when it is missing;
  /// "--set ARG" when it came from an override), for errors found after loading.
  SourceLocation location(const std::string& key_path) const {
    std::string override_arg;
    return locate(key_path, false, &override_arg);
  }

  const std::string& file() const { return file_; }

 private:
  /// A diagnostic without a source line (for --set arguments and whole-file problems).
  void add_plain(SourceLocation where, std::string key_path, std::string message);
  SourceLocation locate(const std::string& key_path, bool at_key, std::string* override_arg) const;

  std::string file_;
  std::vector<std::string> lines_;
  nlohmann::json root_;
  std::map<std::string, SourceLocation> value_at_;
  std::map<std::string, SourceLocation> key_at_;
  std::map<std::string, std::string> overrides_;  ///< key path -> the --set argument
  std::vector<Diagnostic> diagnostics_;
};

/// Largest YAML file read_yaml_file accepts; pipelines and sweeps are a few kilobytes.
constexpr std::uintmax_t kMaxYamlFileBytes = 16u * 1024 * 1024;

/// The bytes of the YAML file `file`, a `what` ("pipeline", "sweep") file. Throws InputError
/// naming the file when it does not exist, is a folder, is larger than kMaxYamlFileBytes or
/// cannot be read.
std::string read_yaml_file(const std::string& file, const std::string& what);

/// A document with `pipeline:` and `grid:` or `points:` is a sweep file, not a pipeline.
inline bool is_sweep_document(const nlohmann::json& root) {
  return root.is_object() && root.contains("pipeline") && (root.contains("grid") || root.contains("points"));
}

/// "a, b, c": the items joined for a message.
std::string join(const std::vector<std::string>& items);

/// A value for a message: a string in quotes, null as "nothing", anything else as JSON.
std::string describe(const nlohmann::json& v);

/// "a.b" + "c" -> "a.b.c"; "" + "c" -> "c".
std::string join_key(const std::string& parent, const std::string& key);
/// "tasks" + 2 -> "tasks[2]".
std::string join_index(const std::string& parent, std::size_t index);

}  // namespace cohandle::detail
