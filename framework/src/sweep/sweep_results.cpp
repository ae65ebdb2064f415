#include "cohandle/sweep/sweep_results.h"

#include <algorithm>
#include <cmath>
#include <fnmatch.h>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"
#include "cohandle/params/resolve_params.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read", {path.string()});
  std::stringstream s;
  s << in.rdbuf();
  nlohmann::json j = nlohmann::json::parse(s.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    throw InputError("not a JSON object (a file that a run was writing when it stopped?); rerun that run", {path.string()});
  }
  return j;
}

// Fills metrics and timings from a run folder's results.json, when there is one.
void read_run_products(const fs::path& folder, RunResult* r) {
  std::error_code ec;
  if (!fs::is_regular_file(folder / "results.json", ec)) return;
  nlohmann::json results = read_json(folder / "results.json");
  if (results.contains("metrics") && results["metrics"].is_object()) r->metrics = results["metrics"];
  if (results.contains("stages") && results["stages"].is_array()) {
    for (const auto& s : results["stages"]) {
      if (s.contains("stage") && s["stage"].is_string() && s.contains("seconds") && s["seconds"].is_number()) {
        r->stage_seconds.emplace_back(s["stage"].get<std::string>(), s["seconds"].get<double>());
      }
    }
  }
  if (results.contains("seconds")) r->seconds = results["seconds"];
  if (r->seed.is_null() && results.contains("seed")) r->seed = results["seed"];
}

void read_point(const fs::path& folder, RunResult* r) {
  std::error_code ec;
  if (!fs::is_regular_file(folder / "point.json", ec)) return;
  nlohmann::json p = read_json(folder / "point.json");
  if (p.contains("values") && p["values"].is_object()) r->values = p["values"];
  if (p.contains("seed")) r->seed = p["seed"];
  if (p.contains("point") && p["point"].is_number_integer()) r->point = p["point"].get<int>();
  r->status = p.value("status", r->status);
  r->error = p.value("error", r->error);
}

// ---- the table --------------------------------------------------------------------------

struct Cell {
  enum Kind { Empty, Text, Number, Summary } kind = Empty;
  std::string text;
  double number = 0;
  bool integer = false;
  FigureSummary summary;
};

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};

Cell text_cell(const std::string& t) {
  Cell c;
  c.kind = Cell::Text;
  c.text = t;
  return c;
}

Cell value_cell(const nlohmann::json& v) {
  Cell c;
  if (v.is_null()) return c;
  if (v.is_number()) {
    c.kind = Cell::Number;
    c.number = v.get<double>();
    c.integer = v.is_number_integer() || v.is_number_unsigned();
    return c;
  }
  return text_cell(v.is_string() ? v.get<std::string>() : v.dump());
}

// The figures of a run: every metric, then the stage timings and the total.
std::vector<std::pair<std::string, nlohmann::json>> figures_of(const RunResult& r) {
  std::vector<std::pair<std::string, nlohmann::json>> f;
  for (const auto& [k, v] : r.metrics.items()) f.emplace_back(k, v);
  for (const auto& [stage, s] : r.stage_seconds) f.emplace_back("seconds." + stage, s);
  if (!r.seconds.is_null()) f.emplace_back("seconds", r.seconds);
  return f;
}

// Metric names sorted (results.json's order), then timings in run order, then the total.
std::vector<std::string> figure_columns(const std::vector<RunResult>& runs) {
  std::set<std::string> metrics;
  std::vector<std::string> stages;
  bool total = false;
  for (const RunResult& r : runs) {
    for (const auto& [k, v] : r.metrics.items()) metrics.insert(k);
    for (const auto& [stage, s] : r.stage_seconds) {
      std::string name = "seconds." + stage;
      if (std::find(stages.begin(), stages.end(), name) == stages.end()) stages.push_back(name);
    }
    total = total || !r.seconds.is_null();
  }
  std::vector<std::string> columns(metrics.begin(), metrics.end());
  columns.insert(columns.end(), stages.begin(), stages.end());
  if (total) columns.push_back("seconds");
  return columns;
}

bool any_seed_varies(const SweepResults& r) { return r.repeat > 1; }

Table per_run_table(const SweepResults& results) {
  Table t;
  t.columns = {"run"};
  t.columns.insert(t.columns.end(), results.keys.begin(), results.keys.end());
  const bool seed = any_seed_varies(results);
  if (seed) t.columns.push_back("seed");
  t.columns.push_back("status");
  const std::vector<std::string> figures = figure_columns(results.runs);
  t.columns.insert(t.columns.end(), figures.begin(), figures.end());
  bool any_error = std::any_of(results.runs.begin(), results.runs.end(), [](const RunResult& r) { return !r.error.empty(); });
  if (any_error) t.columns.push_back("error");
  for (const RunResult& r : results.runs) {
    std::vector<Cell> row = {text_cell(r.run)};
    for (const std::string& k : results.keys) row.push_back(r.values.contains(k) ? value_cell(r.values[k]) : Cell{});
    if (seed) row.push_back(value_cell(r.seed));
    row.push_back(text_cell(r.status));
    std::map<std::string, nlohmann::json> f;
    for (auto& [k, v] : figures_of(r)) f[k] = v;
    for (const std::string& c : figures) row.push_back(f.count(c) ? value_cell(f[c]) : Cell{});
    if (any_error) row.push_back(r.error.empty() ? Cell{} : text_cell(r.error));
    t.rows.push_back(std::move(row));
  }
  return t;
}

struct PointGroup {
  int point = 0;
  nlohmann::json values;
  std::vector<const RunResult*> runs;
  int ok = 0;
};

std::vector<PointGroup> group_points(const SweepResults& results) {
  std::vector<PointGroup> groups;
  std::map<int, std::size_t> at;
  for (const RunResult& r : results.runs) {
    auto [it, inserted] = at.emplace(r.point, groups.size());
    if (inserted) groups.push_back({r.point, r.values, {}, 0});
    PointGroup& g = groups[it->second];
    g.runs.push_back(&r);
    g.ok += r.status == "ok" ? 1 : 0;
  }
  return groups;
}

// A figure over the successful runs of a group; non-numeric values are left out.
FigureSummary group_figure(const PointGroup& g, const std::string& name) {
  std::vector<double> values;
  for (const RunResult* r : g.runs) {
    if (r->status != "ok") continue;
    for (const auto& [k, v] : figures_of(*r)) {
      if (k == name && v.is_number()) values.push_back(v.get<double>());
    }
  }
  return summarize(values);
}

std::string group_status(const PointGroup& g) {
  if (g.ok == static_cast<int>(g.runs.size())) return "ok";
  return std::to_string(g.ok) + "/" + std::to_string(g.runs.size()) + " ok";
}

Table grouped_table(const SweepResults& results) {
  Table t;
  t.columns = {"point"};
  t.columns.insert(t.columns.end(), results.keys.begin(), results.keys.end());
  t.columns.push_back("n");
  t.columns.push_back("status");
  const std::vector<std::string> figures = figure_columns(results.runs);
  t.columns.insert(t.columns.end(), figures.begin(), figures.end());
  for (const PointGroup& g : group_points(results)) {
    std::vector<Cell> row = {value_cell(g.point)};
    for (const std::string& k : results.keys) row.push_back(g.values.contains(k) ? value_cell(g.values[k]) : Cell{});
    row.push_back(value_cell(g.ok));
    row.push_back(text_cell(group_status(g)));
    for (const std::string& c : figures) {
      FigureSummary s = group_figure(g, c);
      Cell cell;
      if (s.n > 0) {
        cell.kind = Cell::Summary;
        cell.summary = s;
      }
      row.push_back(cell);
    }
    t.rows.push_back(std::move(row));
  }
  return t;
}

std::string first_line(const std::string& text, std::size_t max_chars) {
  std::string line = text.substr(0, text.find('\n'));
  if (line.size() > max_chars) line = line.substr(0, max_chars - 3) + "...";
  return line;
}

std::string number_text(const Cell& c) {
  if (c.integer) return std::to_string(static_cast<long long>(std::llround(c.number)));
  return format_number(c.number);
}

// For people: figures to 6 significant digits, a grouped figure as "mean ± std".
std::string human_text(const Cell& c, std::size_t max_text) {
  switch (c.kind) {
    case Cell::Empty: return "";
    case Cell::Text: return first_line(c.text, max_text);
    case Cell::Number: return number_text(c);
    case Cell::Summary: {
      std::string t = format_number(c.summary.mean);
      if (c.summary.n >= 2) t += " ± " + format_number(c.summary.std);
      return t;
    }
  }
  return "";
}

// Display width of UTF-8 text (the ± sign is two bytes, one column).
std::size_t width_of(const std::string& s) {
  std::size_t w = 0;
  for (unsigned char ch : s) w += (ch & 0xC0) != 0x80 ? 1 : 0;
  return w;
}

std::string format_table(const Table& t) {
  std::vector<std::vector<std::string>> text;
  text.push_back(t.columns);
  for (const auto& row : t.rows) {
    std::vector<std::string> line;
    for (const Cell& c : row) line.push_back(human_text(c, 60));
    text.push_back(line);
  }
  std::vector<std::size_t> widths(t.columns.size(), 0);
  for (const auto& line : text) {
    for (std::size_t i = 0; i < line.size(); ++i) widths[i] = std::max(widths[i], width_of(line[i]));
  }
  std::string out;
  for (std::size_t r = 0; r < text.size(); ++r) {
    std::string line;
    for (std::size_t i = 0; i < text[r].size(); ++i) {
      const std::string& cell = text[r][i];
      std::string pad(widths[i] - width_of(cell), ' ');
      bool right = r > 0 && (t.rows[r - 1][i].kind == Cell::Number || t.rows[r - 1][i].kind == Cell::Summary);
      line += (i == 0 ? "" : "  ") + (right ? pad + cell : cell + (i + 1 < text[r].size() ? pad : ""));
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

std::string format_markdown(const Table& t) {
  auto escape = [](std::string s) {
    for (std::size_t at = 0; (at = s.find('|', at)) != std::string::npos; at += 2) s.replace(at, 1, "\\|");
    return s;
  };
  std::string out = "|";
  for (const std::string& c : t.columns) out += " " + escape(c) + " |";
  out += "\n|";
  for (std::size_t i = 0; i < t.columns.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& row : t.rows) {
    out += "|";
    for (const Cell& c : row) out += " " + escape(human_text(c, 80)) + " |";
    out += "\n";
  }
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

// For machines: full precision (JSON's shortest round-trip form) and a grouped figure as two
// columns, <name>.mean and <name>.std.
std::string format_csv(const Table& t) {
  std::vector<bool> grouped(t.columns.size(), false);
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) grouped[i] = grouped[i] || row[i].kind == Cell::Summary;
  }
  std::string out;
  for (std::size_t i = 0; i < t.columns.size(); ++i) {
    if (i > 0) out += ",";
    out += grouped[i] ? csv_field(t.columns[i] + ".mean") + "," + csv_field(t.columns[i] + ".std") : csv_field(t.columns[i]);
  }
  out += "\n";
  for (const auto& row : t.rows) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      if (i > 0) out += ",";
      const Cell& c = row[i];
      if (grouped[i]) {
        if (c.kind == Cell::Summary) out += nlohmann::json(c.summary.mean).dump() + "," + nlohmann::json(c.summary.std).dump();
        else out += ",";
        continue;
      }
      switch (c.kind) {
        case Cell::Empty: break;
        case Cell::Text: out += csv_field(c.text); break;
        case Cell::Number:
          out += c.integer ? std::to_string(static_cast<long long>(std::llround(c.number))) : nlohmann::json(c.number).dump();
          break;
        case Cell::Summary: break;
      }
    }
    out += "\n";
  }
  return out;
}

nlohmann::json results_json(const SweepResults& results) {
  nlohmann::json runs = nlohmann::json::array();
  for (const RunResult& r : results.runs) {
    nlohmann::json stages = nlohmann::json::object();
    for (const auto& [stage, s] : r.stage_seconds) stages[stage] = s;
    runs.push_back({{"run", r.run},
                    {"point", r.point},
                    {"values", r.values},
                    {"seed", r.seed},
                    {"status", r.status},
                    {"error", r.error},
                    {"metrics", r.metrics},
                    {"stages", stages},
                    {"seconds", r.seconds}});
  }
  nlohmann::json j = {{"name", results.name}, {"dir", results.dir}, {"keys", results.keys},
                      {"repeat", results.repeat}, {"runs", runs}};
  if (results.repeat > 1) {
    nlohmann::json points = nlohmann::json::array();
    const std::vector<std::string> figures = figure_columns(results.runs);
    for (const PointGroup& g : group_points(results)) {
      nlohmann::json f = nlohmann::json::object();
      for (const std::string& name : figures) {
        FigureSummary s = group_figure(g, name);
        if (s.n > 0) f[name] = {{"mean", s.mean}, {"std", s.std}, {"n", s.n}};
      }
      points.push_back({{"point", g.point}, {"values", g.values}, {"runs", g.runs.size()}, {"n", g.ok},
                        {"status", group_status(g)}, {"figures", f}});
    }
    j["points"] = points;
  }
  return j;
}

}  // namespace

FigureSummary summarize(const std::vector<double>& values) {
  FigureSummary s;
  s.n = static_cast<int>(values.size());
  if (values.empty()) return s;
  double sum = 0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(values.size());
  if (values.size() >= 2) {
    double sq = 0;
    for (double v : values) sq += (v - s.mean) * (v - s.mean);
    s.std = std::sqrt(sq / static_cast<double>(values.size() - 1));
  }
  return s;
}

SweepResults read_sweep_results(const std::string& dir_text) {
  const fs::path dir = fs::absolute(dir_text).lexically_normal();
  SweepResults results;
  results.dir = dir.string();
  std::error_code ec;
  if (fs::is_regular_file(dir / "sweep.json", ec)) {
    nlohmann::json sweep = read_json(dir / "sweep.json");
    results.name = sweep.value("name", dir.filename().string());
    if (sweep.contains("keys") && sweep["keys"].is_array()) {
      for (const auto& k : sweep["keys"]) {
        if (k.is_string()) results.keys.push_back(k.get<std::string>());
      }
    }
    results.repeat = sweep.value("repeat", 1);
    if (!sweep.contains("runs") || !sweep["runs"].is_array()) {
      throw InputError("sweep.json has no list of runs", {(dir / "sweep.json").string()});
    }
    for (const auto& run : sweep["runs"]) {
      RunResult r;
      r.run = run.value("folder", std::string());
      r.point = run.value("point", 0);
      if (run.contains("values") && run["values"].is_object()) r.values = run["values"];
      if (run.contains("seed")) r.seed = run["seed"];
      r.status = run.value("status", std::string("pending"));
      r.error = run.value("error", std::string());
      // sweep.json's status is the current one: a run not started this time may have an old folder.
      if (!r.run.empty() && (r.status == "ok" || r.status == "failed")) {
        const fs::path folder = dir / r.run;
        const std::string status = r.status, error = r.error;
        read_point(folder, &r);
        r.status = status;
        if (!error.empty()) r.error = error;
        if (r.status == "ok") read_run_products(folder, &r);
      }
      results.runs.push_back(std::move(r));
    }
    return results;
  }
  if (fs::is_regular_file(dir / "results.json", ec)) {
    RunResult r;
    r.run = dir.filename().string();
    r.status = "ok";
    read_point(dir, &r);
    read_run_products(dir, &r);
    for (const auto& [k, v] : r.values.items()) results.keys.push_back(k);
    results.name = r.run;
    results.runs.push_back(std::move(r));
    return results;
  }
  throw InputError("neither sweep.json nor results.json here; give the folder of a sweep (cohandle sweep) or of a run "
                   "(cohandle run)", {dir.string()});
}

std::string format_sweep_results(const SweepResults& results, ResultsFormat format, bool per_run) {
  if (format == ResultsFormat::Json) return results_json(results).dump(2) + "\n";
  const Table t = results.repeat > 1 && !per_run ? grouped_table(results) : per_run_table(results);
  switch (format) {
    case ResultsFormat::Table: return format_table(t);
    case ResultsFormat::Csv: return format_csv(t);
    case ResultsFormat::Markdown: return format_markdown(t);
    case ResultsFormat::Json: break;
  }
  return "";
}

void select_figures(SweepResults* results, const std::vector<std::string>& patterns) {
  if (patterns.empty()) return;
  auto keep = [&](const std::string& name) {
    return std::any_of(patterns.begin(), patterns.end(),
                       [&](const std::string& p) { return fnmatch(p.c_str(), name.c_str(), 0) == 0; });
  };
  for (RunResult& r : results->runs) {
    nlohmann::json metrics = nlohmann::json::object();
    for (const auto& [k, v] : r.metrics.items()) {
      if (keep(k)) metrics[k] = v;
    }
    r.metrics = metrics;
    std::vector<std::pair<std::string, double>> stages;
    for (const auto& st : r.stage_seconds) {
      if (keep("seconds." + st.first)) stages.push_back(st);
    }
    r.stage_seconds = stages;
    if (!keep("seconds")) r.seconds = nullptr;
  }
}

ResultsFormat results_format_from_string(const std::string& name) {
  if (name == "table") return ResultsFormat::Table;
  if (name == "csv") return ResultsFormat::Csv;
  if (name == "md" || name == "markdown") return ResultsFormat::Markdown;
  if (name == "json") return ResultsFormat::Json;
  const std::vector<std::string> names = {"table", "csv", "md", "json"};
  throw InputError("--format '" + name + "' is not one of: table, csv, md, json" + did_you_mean(name, names));
}

}  // namespace cohandle
