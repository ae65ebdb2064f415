#include "yaml_tree.h"

#include <cstdio>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "cohandle/error.h"

namespace cohandle::detail {

std::string join_key(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string join_index(const std::string& parent, std::size_t index) {
  return parent + "[" + std::to_string(index) + "]";
}

namespace {

SourceLocation location_of(const std::string& file, const YAML::Mark& mark) {
  if (mark.is_null()) return {file, 0, 0};
  return {file, mark.line + 1, mark.column + 1};
}

// Plain (unquoted) scalars are typed the way YAML 1.2's core schema types them; quoted ones
// are always strings.
nlohmann::json scalar_to_json(const YAML::Node& node) {
  const std::string& text = node.Scalar();
  if (node.Tag() == "!") return text;
  static const std::regex int_re("[-+]?[0-9]+");
  static const std::regex float_re("[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?");
  if (text == "true" || text == "True" || text == "TRUE") return true;
  if (text == "false" || text == "False" || text == "FALSE") return false;
  if (text == "null" || text == "~" || text.empty()) return nullptr;
  if (std::regex_match(text, int_re)) {
    try {
      return std::stoll(text);
    } catch (const std::out_of_range&) {
      return text;
    }
  }
  if (std::regex_match(text, float_re)) {
    try {
      return std::stod(text);
    } catch (const std::out_of_range&) {
      return text;  // beyond a double (1e999): left a string, which the key's check reports
    }
  }
  return text;
}

// Bounds on what a document may expand to. Aliases let a few lines name millions of values
// (each `*a` repeats the whole anchored value) or a value that contains itself; a pipeline or
// sweep file is a few hundred values.
constexpr std::size_t kMaxValues = 100000;
constexpr int kMaxDepth = 64;

// Thrown out of the conversion; becomes one diagnostic at the offending value.
struct ExpansionError {
  std::string message;
  YAML::Mark mark;
};

struct Converter {
  const std::string& file;
  std::map<std::string, SourceLocation>& value_at;
  std::map<std::string, SourceLocation>& key_at;
  std::vector<std::pair<std::string, SourceLocation>>& duplicates;
  std::vector<YAML::Node> ancestors = {};
  std::size_t values = 0;

  nlohmann::json convert(const YAML::Node& node, const std::string& path) {
    for (const YAML::Node& a : ancestors) {
      if (a.is(node)) {
        throw ExpansionError{"this value contains itself through an alias (*name inside the &name it refers to); "
                             "write the value out instead",
                             node.Mark()};
      }
    }
    if (static_cast<int>(ancestors.size()) >= kMaxDepth) {
      throw ExpansionError{"values nested more than " + std::to_string(kMaxDepth) + " levels deep", node.Mark()};
    }
    if (++values > kMaxValues) {
      throw ExpansionError{"the document expands to more than " + std::to_string(kMaxValues) +
                               " values (aliases repeating anchored values?); a pipeline is far smaller",
                           node.Mark()};
    }
    value_at[path] = location_of(file, node.Mark());
    if (node.IsSequence() || node.IsMap()) ancestors.push_back(node);
    nlohmann::json out = convert_value(node, path);
    if (node.IsSequence() || node.IsMap()) ancestors.pop_back();
    return out;
  }

  nlohmann::json convert_value(const YAML::Node& node, const std::string& path) {
    switch (node.Type()) {
      case YAML::NodeType::Null:
      case YAML::NodeType::Undefined:
        return nullptr;
      case YAML::NodeType::Scalar:
        return scalar_to_json(node);
      case YAML::NodeType::Sequence: {
        nlohmann::json array = nlohmann::json::array();
        std::size_t i = 0;
        for (const YAML::Node& item : node) array.push_back(convert(item, join_index(path, i++)));
        return array;
      }
      case YAML::NodeType::Map: {
        nlohmann::json object = nlohmann::json::object();
        for (auto it = node.begin(); it != node.end(); ++it) {
          std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string("<complex key>");
          std::string child = join_key(path, key);
          if (object.contains(key)) {
            duplicates.emplace_back(child, location_of(file, it->first.Mark()));
            continue;
          }
          key_at[child] = location_of(file, it->first.Mark());
          object[key] = convert(it->second, child);
        }
        return object;
      }
    }
    return nullptr;
  }
};

// Splits "stages.segment.params.x" / "tasks[0].edit" into steps; an index step is "[n]".
bool split_key_path(const std::string& path, std::vector<std::string>* steps) {
  std::string current;
  for (std::size_t i = 0; i < path.size(); ++i) {
    char c = path[i];
    if (c == '.') {
      if (current.empty()) return false;
      steps->push_back(current);
      current.clear();
    } else if (c == '[') {
      if (!current.empty()) steps->push_back(current);
      current.clear();
      std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) return false;
      std::string digits = path.substr(i + 1, close - i - 1);
      for (char d : digits) {
        if (d < '0' || d > '9') return false;
      }
      steps->push_back("[" + digits + "]");
      i = close;
      if (i + 1 < path.size() && path[i + 1] == '.') ++i;
    } else {
      current += c;
    }
  }
  if (!current.empty()) steps->push_back(current);
  return !steps->empty();
}

// The place of the first byte that keeps `text` from being UTF-8 text, or line 0 when there is
// none; `why` says what is wrong. YAML files here are UTF-8 (a UTF-8 byte-order mark is fine).
SourceLocation first_encoding_problem(const std::string& file, const std::string& text, std::string* why) {
  const auto byte = [&](std::size_t i) { return static_cast<unsigned char>(text[i]); };
  if (text.size() >= 2 && ((byte(0) == 0xFF && byte(1) == 0xFE) || (byte(0) == 0xFE && byte(1) == 0xFF))) {
    *why = "the file is UTF-16 (or UTF-32) text; save it as UTF-8";
    return {file, 1, 1};
  }
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const unsigned char c = byte(i);
    std::size_t length = 1;
    if (c == 0) {
      *why = "the file holds a NUL byte: it is binary (or UTF-16/32) data, not UTF-8 text";
      return {file, line, column};
    }
    if (c >= 0x80) {
      length = c >= 0xF0 && c <= 0xF4 ? 4 : c >= 0xE0 ? 3 : c >= 0xC2 && c < 0xE0 ? 2 : 0;
      bool ok = length != 0 && i + length <= text.size();
      for (std::size_t k = 1; ok && k < length; ++k) ok = (byte(i + k) & 0xC0) == 0x80;
      if (!ok) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02X", c);
        *why = std::string("byte ") + hex + " is not UTF-8 text (a file saved as Latin-1 or another code page?); "
               "save the file as UTF-8";
        return {file, line, column};
      }
    }
    if (c == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
    i += length;
  }
  return {file, 0, 0};
}

}  // namespace

void YamlTree::add_plain(SourceLocation where, std::string key_path, std::string message) {
  Diagnostic d;
  d.where = std::move(where);
  d.key_path = std::move(key_path);
  d.message = std::move(message);
  diagnostics_.push_back(std::move(d));
}

YamlTree::YamlTree(const std::string& file, const std::string& text) : file_(file) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) lines_.push_back(line);
  root_ = nlohmann::json::object();
  std::string why;
  const SourceLocation bad = first_encoding_problem(file_, text, &why);
  if (bad.line > 0) {
    add_plain(bad, "", why);
    return;
  }
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    SourceLocation where = location_of(file_, e.mark);
    Diagnostic d;
    d.where = where;
    d.message = "YAML syntax: " + e.msg;
    if (where.line > 0 && where.line <= static_cast<int>(lines_.size())) d.source_line = lines_[where.line - 1];
    diagnostics_.push_back(d);
    return;
  }
  if (!doc.IsDefined() || doc.IsNull()) {
    add_plain(SourceLocation{file_, 1, 1}, "", "the file is empty; a pipeline needs at least version, collection "
                                                "and stages (see docs/pipelines.md)");
    return;
  }
  if (!doc.IsMap()) {
    error("", "a pipeline must be a mapping of keys (version, name, collection, stages, ...)");
    value_at_[""] = location_of(file_, doc.Mark());
    return;
  }
  std::vector<std::pair<std::string, SourceLocation>> duplicates;
  Converter converter{file_, value_at_, key_at_, duplicates};
  try {
    root_ = converter.convert(doc, "");
  } catch (const ExpansionError& e) {
    root_ = nlohmann::json::object();
    value_at_.clear();
    key_at_.clear();
    SourceLocation where = location_of(file_, e.mark);
    Diagnostic d;
    d.where = where;
    d.message = e.message;
    if (where.line > 0 && where.line <= static_cast<int>(lines_.size())) d.source_line = lines_[where.line - 1];
    diagnostics_.push_back(d);
    return;
  }
  for (const auto& [path, where] : duplicates) {
    Diagnostic d;
    d.where = where;
    d.key_path = path;
    d.message = "duplicate key; each key may appear once in a mapping (the first one is at line " +
                std::to_string(key_at_[path].line) + ")";
    if (where.line > 0 && where.line <= static_cast<int>(lines_.size())) d.source_line = lines_[where.line - 1];
    diagnostics_.push_back(d);
  }
}

void YamlTree::apply_override(const std::string& assignment) {
  std::size_t eq = assignment.find('=');
  std::vector<std::string> steps;
  if (eq == std::string::npos || eq == 0 || !split_key_path(assignment.substr(0, eq), &steps)) {
    add_plain(SourceLocation{"--set " + assignment, 0, 0}, "",
              "expected --set key.path=value, e.g. --set stages.segment.plugin=given-labels");
    return;
  }
  std::string key_path = assignment.substr(0, eq);
  nlohmann::json value;
  try {
    YAML::Node node = YAML::Load(assignment.substr(eq + 1));
    std::map<std::string, SourceLocation> ignored_values, ignored_keys;
    std::vector<std::pair<std::string, SourceLocation>> duplicates;
    Converter converter{file_, ignored_values, ignored_keys, duplicates};
    value = converter.convert(node, "");
  } catch (const YAML::Exception& e) {
    add_plain(SourceLocation{"--set " + assignment, 0, 0}, key_path, "value is not valid YAML: " + e.msg);
    return;
  } catch (const ExpansionError& e) {
    add_plain(SourceLocation{"--set " + assignment, 0, 0}, key_path, e.message);
    return;
  }
  nlohmann::json* target = &root_;
  std::string walked;
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const std::string& step = steps[s];
    if (step.front() == '[') {
      std::size_t index = std::stoul(step.substr(1, step.size() - 2));
      walked = join_index(walked, index);
      if (!target->is_array() || index >= target->size()) {
        add_plain(SourceLocation{"--set " + assignment, 0, 0}, key_path,
                  "'" + walked + "' does not exist (a list index must refer to an existing element)");
        return;
      }
      target = &(*target)[index];
    } else {
      walked = join_key(walked, step);
      if (target->is_null()) *target = nlohmann::json::object();
      if (!target->is_object()) {
        add_plain(SourceLocation{"--set " + assignment, 0, 0}, key_path,
                  "cannot set a key inside a value that is not a mapping");
        return;
      }
      target = &(*target)[step];
    }
  }
  *target = value;
  overrides_[key_path] = assignment;
}

SourceLocation YamlTree::locate(const std::string& key_path, bool at_key, std::string* override_arg) const {
  // A value that came from --set (or lies inside one) is reported against that argument.
  for (const auto& [path, arg] : overrides_) {
    if (key_path == path || key_path.rfind(path + ".", 0) == 0 || key_path.rfind(path + "[", 0) == 0) {
      *override_arg = arg;
      return {"--set " + arg, 0, 0};
    }
  }
  const auto& primary = at_key ? key_at_ : value_at_;
  const auto& secondary = at_key ? value_at_ : key_at_;
  // Fall back to the closest enclosing key that exists in the file (e.g. for a missing key).
  std::string path = key_path;
  for (;;) {
    if (auto it = primary.find(path); it != primary.end() && it->second.line > 0) return it->second;
    if (auto it = secondary.find(path); it != secondary.end() && it->second.line > 0) return it->second;
    if (path.empty()) break;
    std::size_t cut = path.find_last_of(".[");
    path = cut == std::string::npos ? std::string() : path.substr(0, cut);
  }
  return {file_, 1, 1};
}

void YamlTree::error(const std::string& key_path, const std::string& message, bool at_key) {
  std::string override_arg;
  SourceLocation where = locate(key_path, at_key, &override_arg);
  Diagnostic d;
  d.where = where;
  d.key_path = key_path;
  d.message = message;
  if (override_arg.empty() && where.line > 0 && where.line <= static_cast<int>(lines_.size())) {
    d.source_line = lines_[where.line - 1];
  }
  diagnostics_.push_back(d);
}

std::string read_yaml_file(const std::string& file, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(file, ec);
  if (!fs::exists(status)) throw InputError("no such " + what + " file", {file});
  if (fs::is_directory(status)) throw InputError("is a folder, not a " + what + " file", {file});
  const auto size = fs::file_size(file, ec);
  if (!ec && size > kMaxYamlFileBytes) {
    throw InputError("is " + std::to_string(size / (1024 * 1024)) + " MiB, too large for a " + what +
                         " file (at most " + std::to_string(kMaxYamlFileBytes / (1024 * 1024)) + " MiB)",
                     {file});
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError("cannot read the " + what + " file (permissions?)", {file});
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

std::string join(const std::vector<std::string>& items) {
  std::string text;
  for (const auto& s : items) text += (text.empty() ? "" : ", ") + s;
  return text;
}

std::string describe(const nlohmann::json& v) {
  if (v.is_string()) return "'" + v.get<std::string>() + "'";
  if (v.is_null()) return "nothing";
  return v.dump();
}

}  // namespace cohandle::detail
