#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "../pipeline/yaml_tree.h"
#include "cohandle/core/fnv1a.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/sweep/sweep.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

const std::vector<std::string> kSweepKeys = {"version", "name", "pipeline", "set", "grid", "points", "repeat"};
constexpr int kMaxRepeat = 1000;
constexpr std::size_t kMaxRuns = 100000;
constexpr std::size_t kMaxDiagnostics = 50;

using detail::describe;
using detail::join;

bool is_int(const nlohmann::json& v) { return v.is_number_integer() || v.is_number_unsigned(); }

// The keys of the mapping at `key` of the document, in file order (nlohmann::json sorts them).
std::vector<std::string> keys_in_file_order(const YAML::Node& mapping) {
  std::vector<std::string> keys;
  if (!mapping || !mapping.IsMap()) return keys;
  for (auto it = mapping.begin(); it != mapping.end(); ++it) {
    if (it->first.IsScalar()) keys.push_back(it->first.Scalar());
  }
  return keys;
}

std::string canonical_text(std::vector<Override> overrides) {
  std::sort(overrides.begin(), overrides.end(), [](const Override& a, const Override& b) { return a.first < b.first; });
  std::string text;
  for (const auto& [key, value] : overrides) text += key + "=" + value.dump() + "\n";
  return text;
}

// Where in the sweep file each override of a run comes from.
struct RunSources {
  std::vector<std::string> arguments;  ///< --set arguments
  std::vector<std::string> sweep_paths;  ///< the sweep key path each argument came from
};

class SweepLoader {
 public:
  SweepLoader(const std::string& file, const std::string& text, const PluginHost& host)
      : tree_(file, text), host_(host), file_(file) {
    try {
      doc_ = YAML::Load(text);
    } catch (const YAML::Exception&) {
      // The tree has reported the syntax error.
    }
  }

  Sweep run() {
    Sweep sweep;
    sweep.file = fs::absolute(file_).lexically_normal().string();
    sweep.name = fs::path(file_).stem().string();
    if (!tree_.diagnostics().empty()) throw_diagnostics();
    const nlohmann::json& root = tree_.root();
    check_keys(root, "", kSweepKeys);

    if (!root.contains("version")) {
      tree_.error("version", "missing; add 'version: 1' as the first line");
    } else if (!is_int(root["version"]) || root["version"].get<long long>() != 1) {
      tree_.error("version", "unsupported sweep version " + describe(root["version"]) + "; this cohandle reads version 1");
    }
    if (root.contains("name")) {
      static const std::regex name_re("[A-Za-z0-9][A-Za-z0-9._-]*");
      const auto& v = root["name"];
      if (!v.is_string() || !std::regex_match(v.get<std::string>(), name_re)) {
        tree_.error("name", "expected a name made of letters, digits, '.', '_' and '-' (it names the sweep's folder "
                            "runs/<name>), got " + describe(v));
      } else {
        sweep.name = v.get<std::string>();
      }
    }
    if (!root.contains("pipeline")) {
      tree_.error("pipeline", "missing; add 'pipeline: PATH' naming the pipeline file to vary (relative to this file)");
    } else if (!root["pipeline"].is_string() || root["pipeline"].get<std::string>().empty()) {
      tree_.error("pipeline", "expected the path of a pipeline file, got " + describe(root["pipeline"]));
    } else {
      fs::path p = root["pipeline"].get<std::string>();
      if (p.is_relative()) p = fs::absolute(file_).parent_path() / p;
      p = p.lexically_normal();
      std::error_code ec;
      if (fs::equivalent(p, fs::absolute(file_), ec)) {
        tree_.error("pipeline", "names this sweep file itself; name the pipeline file whose values the sweep varies");
      } else if (!fs::is_regular_file(p, ec)) {
        tree_.error("pipeline", "no pipeline file " + p.string() + " (a relative path is read from the sweep file's "
                                "folder)");
      } else {
        sweep.pipeline_file = p.string();
      }
    }
    if (root.contains("repeat")) {
      const auto& v = root["repeat"];
      if (!is_int(v) || v.get<long long>() < 1 || v.get<long long>() > kMaxRepeat) {
        tree_.error("repeat", "expected an integer in [1, " + std::to_string(kMaxRepeat) +
                              "] (runs per point, with seeds seed, seed+1, ...), got " + describe(v));
      } else {
        sweep.repeat = v.get<int>();
      }
    }
    if (root.contains("set")) sweep.set = assignments(root["set"], "set", doc_["set"]);

    std::vector<std::pair<std::string, std::vector<nlohmann::json>>> grid;
    if (root.contains("grid")) grid = grid_of(root["grid"]);
    if (root.contains("points")) points_of(root["points"]);
    if (!root.contains("grid") && !root.contains("points")) {
      tree_.error("", "nothing to sweep: add 'grid:' (key path -> list of values) or 'points:' (a list of "
                      "key path -> value mappings)");
    }
    if (!tree_.diagnostics().empty()) throw_diagnostics();

    // The points: the grid's product, then the listed points; each with where its values came from.
    std::vector<std::vector<Override>> points;
    std::vector<std::vector<std::string>> point_sources;
    if (!grid.empty()) {
      std::size_t n = 1;
      for (const auto& [key, values] : grid) n *= values.size();
      if (n > kMaxRuns) {
        tree_.error("grid", "the grid has " + std::to_string(n) + " points, more than " + std::to_string(kMaxRuns) +
                                "; split the sweep");
        throw_diagnostics();
      }
      points = expand_grid(grid);
      for (std::size_t p = 0; p < points.size(); ++p) {
        // Recover each value's index: expand_grid's order is nested loops, the last key fastest.
        std::vector<std::string> sources(grid.size());
        std::size_t rest = p;
        for (std::size_t k = grid.size(); k-- > 0;) {
          std::size_t size = grid[k].second.size();
          sources[k] = detail::join_index(detail::join_key("grid", grid[k].first), rest % size);
          rest /= size;
        }
        point_sources.push_back(sources);
      }
    }
    for (std::size_t j = 0; j < listed_points_.size(); ++j) {
      points.push_back(listed_points_[j]);
      std::vector<std::string> sources;
      for (const auto& [key, value] : listed_points_[j]) {
        sources.push_back(detail::join_key(detail::join_index("points", j), key));
      }
      point_sources.push_back(sources);
    }
    if (points.size() * static_cast<std::size_t>(sweep.repeat) > kMaxRuns) {
      tree_.error("repeat", "the sweep has " + std::to_string(points.size() * static_cast<std::size_t>(sweep.repeat)) +
                                " runs, more than " + std::to_string(kMaxRuns) + "; split the sweep");
      throw_diagnostics();
    }

    // Two equal points would be the same run twice.
    std::map<std::string, std::size_t> seen;
    for (std::size_t p = 0; p < points.size(); ++p) {
      auto [it, inserted] = seen.emplace(canonical_text(points[p]), p);
      if (!inserted) {
        std::string where = p < point_sources.size() && !point_sources[p].empty() ? point_sources[p].front() : "points";
        if (where.rfind("points[", 0) == 0) where = where.substr(0, where.find(']') + 1);
        tree_.error(where, "point " + std::to_string(p) + " has the same values as point " +
                               std::to_string(it->second) + " (" + describe_overrides(points[p]) +
                               "); each point must differ");
      }
    }

    // Column order: grid keys, then keys that only `points` set, in file order.
    for (const auto& [key, values] : grid) sweep.keys.push_back(key);
    for (const auto& point : listed_points_) {
      for (const auto& [key, value] : point) {
        if (std::find(sweep.keys.begin(), sweep.keys.end(), key) == sweep.keys.end()) sweep.keys.push_back(key);
      }
    }
    if (!tree_.diagnostics().empty()) throw_diagnostics();

    validate_runs(&sweep, points, point_sources);
    return sweep;
  }

 private:
  [[noreturn]] void throw_diagnostics() {
    std::vector<Diagnostic> d = tree_.diagnostics();
    if (d.size() > kMaxDiagnostics) d.resize(kMaxDiagnostics);
    throw PipelineError(d);
  }

  void check_keys(const nlohmann::json& object, const std::string& path, const std::vector<std::string>& valid) {
    for (const auto& [key, value] : object.items()) {
      if (std::find(valid.begin(), valid.end(), key) == valid.end()) {
        tree_.error(detail::join_key(path, key), "unknown key" + did_you_mean(key, valid) + "; valid keys here: " + join(valid),
                    true);
      }
    }
  }

  // A key path the sweep may set: "a.b[2].c"; not the output folder, which the sweep chooses.
  bool check_key_path(const std::string& key, const std::string& sweep_path) {
    static const std::regex key_re(R"([A-Za-z0-9_-]+(\[[0-9]+\])*(\.[A-Za-z0-9_-]+(\[[0-9]+\])*)*)");
    if (!std::regex_match(key, key_re)) {
      tree_.error(sweep_path, "'" + key + "' is not a key path; write the pipeline keys joined by dots, e.g. "
                              "stages.cluster.plugin or collection.count", true);
      return false;
    }
    if (key == "output" || key == "output.dir") {
      tree_.error(sweep_path, "the sweep chooses each run's folder (<out>/<index>-<hash>/); set the sweep's folder "
                              "with 'cohandle sweep --out DIR' and vary output.segments or output.format one by one",
                  true);
      return false;
    }
    return true;
  }

  // `set:` and each entry of `points:`: key path -> value, in file order.
  std::vector<Override> assignments(const nlohmann::json& object, const std::string& path, const YAML::Node& node) {
    std::vector<Override> result;
    if (!object.is_object() || object.empty()) {
      tree_.error(path, "expected a mapping of key paths to values, e.g. '{ collection.count: 5 }', got " +
                            describe(object));
      return result;
    }
    for (const std::string& key : keys_in_file_order(node)) {
      if (!object.contains(key)) continue;
      if (!check_key_path(key, detail::join_key(path, key))) continue;
      result.emplace_back(key, object[key]);
    }
    return result;
  }

  std::vector<std::pair<std::string, std::vector<nlohmann::json>>> grid_of(const nlohmann::json& g) {
    std::vector<std::pair<std::string, std::vector<nlohmann::json>>> grid;
    if (!g.is_object() || g.empty()) {
      tree_.error("grid", "expected a mapping of key paths to lists of values, e.g. "
                          "'{ stages.cluster.plugin: [gmm, constrained-mean-shift] }', got " + describe(g));
      return grid;
    }
    for (const std::string& key : keys_in_file_order(doc_["grid"])) {
      if (!g.contains(key)) continue;
      const std::string path = detail::join_key("grid", key);
      if (!check_key_path(key, path)) continue;
      const auto& values = g[key];
      if (!values.is_array()) {
        tree_.error(path, "expected a list of values, e.g. [5, 10], got " + describe(values) +
                              " (a single value for every point goes under 'set:')");
        continue;
      }
      if (values.empty()) {
        tree_.error(path, "the list is empty, so the grid has no points; give at least one value or remove the key");
        continue;
      }
      std::set<std::string> distinct;
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (!distinct.insert(values[i].dump()).second) {
          tree_.error(detail::join_index(path, i), describe(values[i]) + " is listed twice; remove the repeat "
                                                   "(use 'repeat: N' to run each point over several seeds)");
        }
      }
      if (std::find_if(sweep_set_keys().begin(), sweep_set_keys().end(), [&](const std::string& k) { return k == key; }) !=
          sweep_set_keys().end()) {
        tree_.error(path, "also set under 'set:'; keep it in one place", true);
      }
      grid.emplace_back(key, std::vector<nlohmann::json>(values.begin(), values.end()));
    }
    return grid;
  }

  const std::vector<std::string>& sweep_set_keys() {
    if (!set_keys_ready_) {
      const nlohmann::json& root = tree_.root();
      if (root.contains("set") && root["set"].is_object()) {
        for (const auto& [key, value] : root["set"].items()) set_keys_.push_back(key);
      }
      set_keys_ready_ = true;
    }
    return set_keys_;
  }

  void points_of(const nlohmann::json& p) {
    if (!p.is_array() || p.empty()) {
      tree_.error("points", "expected a non-empty list of points, e.g. '- { stages.cluster.plugin: gmm, "
                            "collection.count: 20 }', got " + describe(p));
      return;
    }
    for (std::size_t j = 0; j < p.size(); ++j) {
      std::string path = detail::join_index("points", j);
      YAML::Node node = doc_["points"] && doc_["points"].IsSequence() ? doc_["points"][j] : YAML::Node();
      listed_points_.push_back(assignments(p[j], path, node));
    }
  }

  // Every run's pipeline goes through load_pipeline; its problems are reported at the sweep
  // value that caused them when they lie in a value the sweep set.
  void validate_runs(Sweep* sweep, const std::vector<std::vector<Override>>& points,
                     const std::vector<std::vector<std::string>>& point_sources) {
    // The pipeline with only `set` must validate by itself; else every run would repeat its errors.
    RunSources base;
    for (const auto& [key, value] : sweep->set) {
      base.arguments.push_back(key + "=" + value.dump());
      base.sweep_paths.push_back(detail::join_key("set", key));
    }
    if (!load(*sweep, base, "", nullptr)) throw_diagnostics();

    const int total = static_cast<int>(points.size()) * sweep->repeat;
    for (std::size_t p = 0; p < points.size(); ++p) {
      RunSources sources;
      std::vector<Override> overrides;
      for (std::size_t s = 0; s < sweep->set.size(); ++s) {
        const std::string& key = sweep->set[s].first;
        bool replaced = std::any_of(points[p].begin(), points[p].end(), [&](const Override& o) { return o.first == key; });
        if (replaced) continue;
        overrides.push_back(sweep->set[s]);
        sources.arguments.push_back(base.arguments[s]);
        sources.sweep_paths.push_back(base.sweep_paths[s]);
      }
      nlohmann::json values = nlohmann::json::object();
      for (std::size_t v = 0; v < points[p].size(); ++v) {
        const auto& [key, value] = points[p][v];
        overrides.push_back(points[p][v]);
        values[key] = value;
        sources.arguments.push_back(key + "=" + value.dump());
        sources.sweep_paths.push_back(point_sources[p][v]);
      }
      const std::string context = " [point " + std::to_string(p) + ": " + describe_overrides(points[p]) + "]";
      Pipeline pipeline;
      if (!load(*sweep, sources, context, &pipeline)) continue;
      const unsigned long long base_seed = pipeline.seed;
      for (int k = 0; k < sweep->repeat; ++k) {
        SweepRun run;
        run.index = static_cast<int>(sweep->runs.size());
        run.point = static_cast<int>(p);
        run.repeat = k;
        run.values = values;
        run.overrides = overrides;
        run.seed = base_seed + static_cast<unsigned long long>(k);
        RunSources run_sources = sources;
        if (sweep->repeat > 1) {
          run.overrides.emplace_back("seed", run.seed);
          run_sources.arguments.push_back("seed=" + std::to_string(run.seed));
          run_sources.sweep_paths.push_back("repeat");
        }
        Pipeline resolved = pipeline;
        if (sweep->repeat > 1 && !load(*sweep, run_sources, context, &resolved)) continue;
        nlohmann::json j = to_json(resolved);
        j["output"].erase("dir");
        run.pipeline_hash = overrides_hash({{"pipeline", j}});
        run.folder = run_folder_name(run.index, total, run.overrides);
        sweep->runs.push_back(std::move(run));
      }
      if (tree_.diagnostics().size() >= kMaxDiagnostics) break;
    }
    sweep->points = static_cast<int>(points.size());
    if (!tree_.diagnostics().empty()) throw_diagnostics();
  }

  // Loads the pipeline with `sources.arguments`; on failure moves its diagnostics into the
  // sweep's, mapped to the sweep file where they lie in a value the sweep set.
  bool load(const Sweep& sweep, const RunSources& sources, const std::string& context, Pipeline* out) {
    try {
      Pipeline p = load_pipeline(sweep.pipeline_file, sources.arguments, host_);
      if (out) *out = p;
      return true;
    } catch (const PipelineError& e) {
      for (const Diagnostic& d : e.diagnostics()) {
        const std::string set_prefix = "--set ";
        std::string inner = d.key_path.empty() ? d.message : d.key_path + ": " + d.message;
        if (d.where.file.rfind(set_prefix, 0) == 0) {
          const std::string argument = d.where.file.substr(set_prefix.size());
          std::string sweep_path;
          for (std::size_t a = 0; a < sources.arguments.size(); ++a) {
            if (sources.arguments[a] == argument) sweep_path = sources.sweep_paths[a];
          }
          bool at_key = d.message.rfind("unknown", 0) == 0 || d.message.rfind("expected --set", 0) == 0 ||
                        d.message.find("does not exist") != std::string::npos;
          // A key the pipeline does not have is reported at the key, once for all its values.
          if (at_key && sweep_path.rfind("grid.", 0) == 0 && !sweep_path.empty() && sweep_path.back() == ']') {
            sweep_path = sweep_path.substr(0, sweep_path.rfind('['));
          }
          // A value in the grid is reported once, whichever points it takes part in.
          std::string message = "the pipeline rejects this: " + inner;
          if (reported_.insert(sweep_path + "\n" + message).second) tree_.error(sweep_path, message, at_key);
        } else {
          Diagnostic copy = d;
          copy.message += context;
          if (reported_.insert(format_diagnostic(copy)).second) tree_.diagnostics().push_back(copy);
        }
      }
      return false;
    }
  }

  detail::YamlTree tree_;
  YAML::Node doc_;
  const PluginHost& host_;
  std::string file_;
  std::vector<std::vector<Override>> listed_points_;
  std::vector<std::string> set_keys_;
  bool set_keys_ready_ = false;
  std::set<std::string> reported_;
};

}  // namespace

std::vector<std::string> SweepRun::set_arguments() const {
  std::vector<std::string> arguments;
  for (const auto& [key, value] : overrides) arguments.push_back(key + "=" + value.dump());
  return arguments;
}

std::vector<std::vector<Override>> expand_grid(
    const std::vector<std::pair<std::string, std::vector<nlohmann::json>>>& grid) {
  std::vector<std::vector<Override>> points(1);
  for (const auto& [key, values] : grid) {
    std::vector<std::vector<Override>> next;
    next.reserve(points.size() * values.size());
    for (const auto& point : points) {
      for (const auto& value : values) {
        next.push_back(point);
        next.back().emplace_back(key, value);
      }
    }
    points = std::move(next);
  }
  if (grid.empty()) points.clear();
  return points;
}

std::string overrides_hash(const std::vector<Override>& overrides) {
  const std::uint64_t h = Fnv1a().add(canonical_text(overrides)).value();
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(h));
  return std::string(text, 8);
}

std::string run_folder_name(int index, int total_runs, const std::vector<Override>& overrides) {
  int width = 3;
  for (int n = std::max(total_runs - 1, 0); n >= 1000; n /= 10) ++width;
  std::string number = std::to_string(index);
  if (static_cast<int>(number.size()) < width) number.insert(0, static_cast<std::size_t>(width) - number.size(), '0');
  return number + "-" + overrides_hash(overrides);
}

std::string describe_overrides(const std::vector<Override>& overrides) {
  std::string text;
  for (const auto& [key, value] : overrides) {
    text += (text.empty() ? "" : ", ") + key + "=" + (value.is_string() ? value.get<std::string>() : value.dump());
  }
  return text;
}

nlohmann::json to_json(const Sweep& sweep) {
  nlohmann::json runs = nlohmann::json::array();
  for (const SweepRun& r : sweep.runs) {
    nlohmann::json overrides = nlohmann::json::array();
    for (const auto& [key, value] : r.overrides) overrides.push_back({{"key", key}, {"value", value}});
    runs.push_back({{"index", r.index},
                    {"point", r.point},
                    {"repeat", r.repeat},
                    {"folder", r.folder},
                    {"values", r.values},
                    {"overrides", overrides},
                    {"seed", r.seed},
                    {"pipeline_hash", r.pipeline_hash}});
  }
  return {{"version", 1},
          {"name", sweep.name},
          {"sweep_file", sweep.file},
          {"pipeline", sweep.pipeline_file},
          {"keys", sweep.keys},
          {"repeat", sweep.repeat},
          {"points", sweep.points},
          {"runs", runs}};
}

bool is_sweep_file(const std::string& file) {
  try {
    detail::YamlTree tree(file, detail::read_yaml_file(file, "sweep"));
    return tree.diagnostics().empty() && detail::is_sweep_document(tree.root());
  } catch (const InputError&) {
    return false;
  }
}

Sweep load_sweep(const std::string& file, const PluginHost& host) {
  const std::string text = detail::read_yaml_file(file, "sweep");
  // An empty file gets a sweep's advice, not a pipeline's.
  bool blank = true;
  std::istringstream lines(text);
  for (std::string line; blank && std::getline(lines, line);) {
    std::size_t first = line.find_first_not_of(" \t\r");
    blank = first == std::string::npos || line[first] == '#';
  }
  if (blank) {
    throw InputError("the sweep file is empty; a sweep needs at least version, pipeline and grid (see "
                     "docs/ablations.md)", {file, 1, 1});
  }
  SweepLoader loader(file, text, host);
  return loader.run();
}

}  // namespace cohandle
