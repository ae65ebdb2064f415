#include "cohandle/plugin/plugin_report.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace cohandle {

namespace {

using Row = std::vector<std::string>;

// Left-aligned columns two spaces apart; the last column is not padded so lines carry no
// trailing blanks.
std::string format_table(const std::vector<Row>& rows, const std::string& indent) {
  std::vector<std::size_t> widths;
  for (const Row& row : rows) {
    if (widths.size() < row.size()) widths.resize(row.size(), 0);
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  std::string out;
  for (const Row& row : rows) {
    std::string line = indent;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c];
      if (c + 1 < row.size()) line += std::string(widths[c] - row[c].size() + 2, ' ');
    }
    out += line + "\n";
  }
  return out;
}

std::string number_text(double x) {
  std::ostringstream out;
  if (std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 1e15) {
    out << static_cast<long long>(x);
  } else {
    out << x;
  }
  return out.str();
}

std::string type_text(const ParamSpec& p) {
  if (p.type == ParamType::List) return "list<" + to_string(p.element_type) + ">";
  return to_string(p.type);
}

std::string range_text(const ParamSpec& p) {
  if (p.type == ParamType::Enum) {
    std::string choices;
    for (const std::string& c : p.choices) choices += (choices.empty() ? "" : " | ") + c;
    return choices;
  }
  if (p.min && p.max) return "[" + number_text(*p.min) + ", " + number_text(*p.max) + "]";
  if (p.min) return ">= " + number_text(*p.min);
  if (p.max) return "<= " + number_text(*p.max);
  return "-";
}

std::string default_text(const ParamSpec& p) {
  // Strings are shown as written in a pipeline file, without JSON quotes.
  if (p.default_value.is_string()) {
    const std::string s = p.default_value.get<std::string>();
    return s.empty() ? "\"\"" : s;
  }
  return p.default_value.dump();
}

std::string or_dash(const std::string& s) { return s.empty() ? "-" : s; }

}  // namespace

std::string format_plugin_list(const PluginHost& host) {
  std::string out;
  if (host.plugins().empty()) {
    out += "No plugins found. Search path:\n";
    for (const std::string& entry : host.search_path()) out += "  " + entry + "\n";
  } else {
    std::vector<Row> rows = {{"PLUGIN", "VERSION", "STAGES", "LIBRARY"}};
    for (const PluginInfo& p : host.plugins()) {
      std::string stages;
      for (const StageInfo& s : p.stages) stages += (stages.empty() ? "" : ", ") + to_string(s.kind) + ":" + s.name;
      rows.push_back({p.name, or_dash(p.version), or_dash(stages), p.library_path});
    }
    out += format_table(rows, "");
  }
  if (!host.broken().empty()) {
    out += "\nBroken libraries:\n";
    for (const BrokenLibrary& b : host.broken()) out += "  " + b.library_path + "\n    " + b.reason + "\n";
  }
  if (!host.warnings().empty()) {
    out += "\nWarnings:\n";
    for (const std::string& w : host.warnings()) out += "  " + w + "\n";
  }
  return out;
}

std::string format_plugin_inspect(const PluginInfo& plugin) {
  std::string out;
  out += "Plugin:      " + plugin.name + "\n";
  out += "Version:     " + or_dash(plugin.version) + "\n";
  out += "Library:     " + plugin.library_path + "\n";
  out += "ABI:         " + std::to_string(plugin.abi_major) + "." + std::to_string(plugin.abi_minor) + "\n";
  out += "Description: " + or_dash(plugin.description) + "\n";
  for (const StageInfo& s : plugin.stages) {
    out += "\nStage " + to_string(s.kind) + ":" + s.name + "\n";
    if (!s.description.empty()) out += "  " + s.description + "\n";
    if (s.schema.params.empty()) {
      out += "  (no parameters)\n";
      continue;
    }
    std::vector<Row> rows = {{"NAME", "TYPE", "DEFAULT", "RANGE", "UNIT", "DOC"}};
    for (const ParamSpec& p : s.schema.params) {
      rows.push_back({p.name, type_text(p), default_text(p), range_text(p), or_dash(p.unit), or_dash(p.doc)});
    }
    out += format_table(rows, "  ");
  }
  return out;
}

}  // namespace cohandle
