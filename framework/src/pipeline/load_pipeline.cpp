#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "cohandle/core/format_number.h"
#include "cohandle/generate/generator.h"
#include "cohandle/learn/learn_handles.h"
#include "cohandle/learn/seed_clusters.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/pipeline/pipeline.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/propagate/dof_value.h"
#include "cohandle/propagate/propagation_options.h"
#include "yaml_tree.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

const std::vector<std::string> kTopKeys = {"version", "name", "seed", "collection", "stages", "semantic", "tasks", "output"};
const std::vector<std::string> kCollectionKeys = {"generate", "count", "seed", "density", "parameters", "path", "labels"};
const std::vector<std::string> kLabelModes = {"auto", "obj-groups", "gltf-nodes", "label-files", "none"};
const std::vector<std::string> kStageKeys = {"plugin", "params", "time_limit"};
// Bound on a stage call's time limit: about eleven days.
constexpr double kMaxTimeLimitSeconds = 1e6;
const std::vector<std::string> kTaskKinds = {"edit", "alter", "semantic", "co-deform", "style-transfer", "reconstruct"};
const std::vector<std::string> kReconstructKeys = {"shape", "segment"};
const std::vector<std::string> kStyleTransferKeys = {"shape", "target", "transfer"};
const std::vector<std::string> kStyleTargetKeys = {"run"};
const std::vector<std::string> kSemanticTaskKeys = {"shape", "set"};
const std::vector<std::string> kTaskKeys = {"shape", "handle", "set", "silhouette", "edits", "propagate"};
const std::vector<std::string> kEditKeys = {"handle", "set", "silhouette"};
const std::vector<std::string> kSilhouetteKeys = {"view", "points", "space", "outline", "far_side"};
const std::vector<std::string> kOutputKeys = {"dir", "segments", "format", "cache"};
const std::vector<std::string> kOutputFormats = {"obj", "ply", "glb"};

using detail::describe;
using detail::join;

class Validator {
 public:
  Validator(detail::YamlTree& tree, const PluginHost& host, const std::string& file)
      : tree_(tree), host_(host), file_(file) {}

  Pipeline run() {
    Pipeline p;
    p.file = file_;
    const nlohmann::json& root = tree_.root();
    if (!root.is_object()) return p;
    if (detail::is_sweep_document(root)) {
      // One clear message instead of a list of unknown and missing keys.
      tree_.error("", "this is a sweep file (it has 'pipeline:' and 'grid:' or 'points:'), not a pipeline; run it with "
                      "'cohandle sweep FILE', or give the pipeline file its 'pipeline:' key names");
      return p;
    }
    check_keys(root, "", kTopKeys);

    if (!root.contains("version")) {
      tree_.error("version", "missing; add 'version: 1' as the first line");
    } else if (!is_int(root["version"]) || root["version"].get<long long>() != 1) {
      tree_.error("version", "unsupported pipeline version " + describe(root["version"]) +
                                 "; this cohandle reads version 1");
    }

    p.name = fs::path(file_).stem().string();
    if (root.contains("name")) {
      const auto& v = root["name"];
      static const std::regex name_re("[A-Za-z0-9][A-Za-z0-9._-]*");
      if (!v.is_string() || !std::regex_match(v.get<std::string>(), name_re)) {
        tree_.error("name", "expected a name made of letters, digits, '.', '_' and '-' (it names the output "
                            "folder), got " + describe(v));
      } else {
        p.name = v.get<std::string>();
      }
    }

    if (root.contains("seed")) p.seed = get_seed(root["seed"], "seed");

    if (!root.contains("collection")) {
      tree_.error("collection", "missing; add e.g. 'collection: { generate: cars, count: 10, seed: 1 }' or "
                                "'collection: { path: models/ }'");
    } else {
      p.collection = collection(root["collection"]);
    }

    if (!root.contains("stages")) {
      tree_.error("stages", "missing; add at least 'stages: { segment: { plugin: given-labels } }'");
    } else {
      p.stages = stages(root["stages"]);
    }

    // Semantic parameters first: semantic tasks name them.
    if (root.contains("semantic")) p.semantic = semantic(root["semantic"]);
    semantic_ = p.semantic;
    if (root.contains("tasks")) p.tasks = tasks(root["tasks"]);
    if (!p.tasks.empty() && root.contains("stages") && root["stages"].is_object()) {
      for (const char* needed : {"cluster", "propagate"}) {
        if (!root["stages"].contains(needed)) {
          tree_.error("tasks", std::string("tasks need the '") + needed + "' stage (" +
                                   (std::string(needed) == "cluster" ? "the handle model is learned after it"
                                                                     : "it solves the propagation") +
                                   "); add stages." + needed + (std::string(needed) == "propagate" ? ", e.g. 'propagate: { plugin: sqp }'" : ""),
                      true);
        }
      }
    }

    p.output.dir = (fs::current_path() / "out" / p.name).string();
    if (root.contains("output")) output(root["output"], &p.output);
    p.seeds = seeds_;
    p.learn = learn_;
    p.propagation = propagation_;
    return p;
  }

 private:
  static bool is_int(const nlohmann::json& v) { return v.is_number_integer() || v.is_number_unsigned(); }

  void check_keys(const nlohmann::json& object, const std::string& path, const std::vector<std::string>& valid) {
    for (const auto& [key, value] : object.items()) {
      if (std::find(valid.begin(), valid.end(), key) == valid.end()) {
        tree_.error(detail::join_key(path, key),
                    "unknown key" + did_you_mean(key, valid) + "; valid keys here: " + join(valid), true);
      }
    }
  }

  bool expect_object(const nlohmann::json& v, const std::string& path, const std::string& example) {
    if (v.is_object()) return true;
    tree_.error(path, "expected a mapping (" + example + "), got " + describe(v));
    return false;
  }

  // Sets *out to v when it is one of `choices`, else reports it with the valid ones.
  void choice(const nlohmann::json& v, const std::string& path, const std::vector<std::string>& choices,
              std::string* out) {
    std::string word = v.is_string() ? v.get<std::string>() : v.dump();
    if (v.is_string() && std::find(choices.begin(), choices.end(), word) != choices.end()) {
      *out = word;
      return;
    }
    tree_.error(path, describe(v) + " is not one of: " + join(choices) + did_you_mean(word, choices));
  }

  unsigned long long get_seed(const nlohmann::json& v, const std::string& path) {
    if (!is_int(v) || v.get<long long>() < 0) {
      tree_.error(path, "expected a non-negative integer seed, got " + describe(v));
      return 1;
    }
    return v.get<unsigned long long>();
  }

  // `parameters: { NAME: MEAN }` or `{ NAME: { mean: M, std: S } }`: changed distributions of a
  // generated family's independent parameters.
  std::map<std::string, ParameterDistribution> distributions(const std::string& family, const nlohmann::json& v) {
    std::map<std::string, ParameterDistribution> out;
    if (!expect_object(v, "collection.parameters", "{ wheel_radius: { mean: 0.4, std: 0.02 } }")) return out;
    for (const auto& [name, entry] : v.items()) {
      const std::string path = "collection.parameters." + name;
      double mean = 0.0, std = -1.0;
      if (entry.is_number()) {
        mean = entry.get<double>();
      } else if (entry.is_object()) {
        check_keys(entry, path, {"mean", "std"});
        if (!entry.contains("mean") || !entry["mean"].is_number()) {
          tree_.error(path + ".mean", "expected a number (the parameter's new mean)");
          continue;
        }
        mean = entry["mean"].get<double>();
        if (entry.contains("std")) {
          if (!entry["std"].is_number() || entry["std"].get<double>() < 0) {
            tree_.error(path + ".std", "expected a number >= 0, got " + describe(entry["std"]));
            continue;
          }
          std = entry["std"].get<double>();
        }
      } else {
        tree_.error(path, "expected a mean or { mean: M, std: S }, got " + describe(entry));
        continue;
      }
      try {
        out[name] = changed_distribution(family, name, mean, std);
      } catch (const InputError& e) {
        tree_.error(path, e.message());
      }
    }
    return out;
  }

  CollectionSpec collection(const nlohmann::json& c) {
    CollectionSpec spec;
    if (!expect_object(c, "collection", "{ generate: cars, count: 10 } or { path: folder }")) return spec;
    check_keys(c, "collection", kCollectionKeys);
    bool has_generate = c.contains("generate");
    bool has_path = c.contains("path");
    if (has_generate == has_path) {
      tree_.error("collection", has_generate ? "give either 'generate' or 'path', not both"
                                             : "missing the source: add 'generate: FAMILY' (one of " +
                                                   join(family_names()) + ") or 'path: FOLDER'");
      return spec;
    }
    if (has_generate) {
      const auto& family = c["generate"];
      std::vector<std::string> families = family_names();
      if (!family.is_string() || std::find(families.begin(), families.end(), family.get<std::string>()) ==
                                     families.end()) {
        std::string word = family.is_string() ? family.get<std::string>() : family.dump();
        tree_.error("collection.generate", "unknown family " + describe(family) + did_you_mean(word, families) +
                                               "; built-in families: " + join(families));
      } else {
        spec.generate = family.get<std::string>();
      }
      if (c.contains("count")) {
        const auto& v = c["count"];
        if (!is_int(v) || v.get<long long>() < 1 || v.get<long long>() > 100000) {
          tree_.error("collection.count", "expected an integer in [1, 100000], got " + describe(v));
        } else {
          spec.count = v.get<int>();
        }
      }
      if (c.contains("seed")) spec.seed = get_seed(c["seed"], "collection.seed");
      if (c.contains("density")) {
        const auto& v = c["density"];
        if (!v.is_number() || v.get<double>() <= 0 || v.get<double>() > 1000) {
          tree_.error("collection.density", "expected a number in (0, 1000], got " + describe(v));
        } else {
          spec.density = v.get<double>();
        }
      }
      if (c.contains("parameters") && !spec.generate.empty()) spec.parameters = distributions(spec.generate, c["parameters"]);
      if (c.contains("labels")) tree_.error("collection.labels", "only for 'path' collections; generated models "
                                                                 "always carry their part labels", true);
    } else {
      const auto& v = c["path"];
      if (!v.is_string() || v.get<std::string>().empty()) {
        tree_.error("collection.path", "expected a folder path, got " + describe(v));
      } else {
        fs::path folder = v.get<std::string>();
        if (folder.is_relative()) folder = fs::absolute(file_).parent_path() / folder;
        folder = folder.lexically_normal();
        std::error_code ec;
        if (!fs::is_directory(folder, ec)) {
          tree_.error("collection.path", "folder " + folder.string() + " does not exist (a relative path is read "
                                         "from the pipeline file's folder)");
        }
        spec.path = folder.string();
      }
      if (c.contains("labels")) choice(c["labels"], "collection.labels", kLabelModes, &spec.labels);
      for (const char* key : {"count", "seed", "density", "parameters"}) {
        if (c.contains(key)) {
          tree_.error(std::string("collection.") + key, "only for 'generate' collections", true);
        }
      }
    }
    return spec;
  }

  std::vector<StageSpec> stages(const nlohmann::json& s) {
    std::vector<StageSpec> result;
    if (!expect_object(s, "stages", "{ segment: { plugin: given-labels } }")) return result;
    std::vector<std::string> kinds;
    for (StageKind k : {StageKind::Segment, StageKind::Abstract, StageKind::Cluster, StageKind::Propagate,
                        StageKind::Deform}) {
      kinds.push_back(to_string(k));
    }
    kinds.push_back("seeds");
    kinds.push_back("learn");
    kinds.push_back("propagation");
    for (const auto& [key, value] : s.items()) {
      std::string path = "stages." + key;
      if (key == "seeds" || key == "learn") {
        nlohmann::json resolved = core_options(value, path, key == "seeds" ? seed_options_schema() : learn_options_schema());
        (key == "seeds" ? seeds_ : learn_) = resolved;
        continue;
      }
      if (key == "propagation") {
        propagation_ = core_options(value, path, propagation_options_schema());
        continue;
      }
      auto kind = stage_kind_from_string(key);
      if (!kind) {
        tree_.error(path, "unknown stage" + did_you_mean(key, kinds) + "; stages: " + join(kinds), true);
        continue;
      }
      if (!expect_object(value, path, "{ plugin: NAME, params: { ... } }")) continue;
      check_keys(value, path, kStageKeys);
      if (!value.contains("plugin") || !value["plugin"].is_string()) {
        std::vector<std::string> names = host_.stage_names(*kind);
        tree_.error(path + ".plugin", std::string(value.contains("plugin") ? "expected a plugin name" : "missing") +
                                          "; installed " + key + " stages: " +
                                          (names.empty() ? std::string("none") : join(names)));
        continue;
      }
      std::string name = value["plugin"].get<std::string>();
      const StageInfo* info = host_.find_stage(*kind, name);
      if (info == nullptr) {
        std::vector<std::string> names = host_.stage_names(*kind);
        std::string hint = names.empty() ? "no " + key + " stage is installed" : "installed " + key + " stages: " + join(names);
        if (!host_.broken().empty()) {
          hint += "; " + std::to_string(host_.broken().size()) +
                  " plugin libraries failed to load (cohandle plugins list shows why)";
        }
        tree_.error(path + ".plugin", "no " + key + " stage named '" + name + "'" + did_you_mean(name, names) + "; " +
                                          hint);
        continue;
      }
      std::vector<ParamIssue> issues;
      nlohmann::json params = resolve_params(info->schema, value.contains("params") ? value["params"] : nlohmann::json(),
                                             &issues);
      for (const ParamIssue& issue : issues) {
        std::string key_path = path + ".params";
        bool at_key = false;
        if (!issue.key.empty()) {
          std::size_t bracket = issue.key.find('[');
          std::string param = issue.key.substr(0, bracket);
          key_path = detail::join_key(key_path, param) + (bracket == std::string::npos ? "" : issue.key.substr(bracket));
          at_key = issue.message.rfind("unknown parameter", 0) == 0;
        }
        tree_.error(key_path, issue.message, at_key);
      }
      double time_limit = 0;
      if (value.contains("time_limit")) {
        const nlohmann::json& t = value["time_limit"];
        if (!t.is_number() || !(t.get<double>() > 0) || t.get<double>() > kMaxTimeLimitSeconds) {
          tree_.error(path + ".time_limit", "expected the seconds one call of the stage may take, a number in (0, " +
                                                std::to_string(static_cast<long long>(kMaxTimeLimitSeconds)) +
                                                "], got " + describe(t));
        } else {
          time_limit = t.get<double>();
        }
      }
      result.push_back({*kind, name, params, time_limit});
    }
    std::sort(result.begin(), result.end(),
              [](const StageSpec& a, const StageSpec& b) { return static_cast<int>(a.kind) < static_cast<int>(b.kind); });
    if (std::none_of(result.begin(), result.end(), [](const StageSpec& st) { return st.kind == StageKind::Segment; }) &&
        !s.contains("segment")) {
      tree_.error("stages", "missing the 'segment' stage, which every pipeline starts with; add "
                            "'segment: { plugin: given-labels }'");
    }
    // Each stage consumes the product of the one before it.
    const std::vector<std::pair<std::string, std::string>> needs = {
        {"cluster", "abstract"}, {"seeds", "cluster"},           {"learn", "cluster"},
        {"propagate", "cluster"}, {"propagation", "propagate"}, {"deform", "propagate"}};
    for (const auto& [stage, needed] : needs) {
      if (s.contains(stage) && !s.contains(needed)) {
        tree_.error("stages." + stage, "needs the '" + needed + "' stage, whose result it works on; add stages." + needed, true);
      }
    }
    return result;
  }

  // Core steps take their options directly: `learn: { translation_std: 0.05 }`.
  nlohmann::json core_options(const nlohmann::json& value, const std::string& path, const ParamSchema& schema) {
    std::vector<ParamIssue> issues;
    nlohmann::json resolved = resolve_params(schema, value, &issues);
    for (const ParamIssue& issue : issues) {
      bool at_key = issue.message.rfind("unknown parameter", 0) == 0;
      std::size_t bracket = issue.key.find('[');
      std::string key_path = issue.key.empty() ? path
                                               : detail::join_key(path, issue.key.substr(0, bracket)) +
                                                     (bracket == std::string::npos ? "" : issue.key.substr(bracket));
      tree_.error(key_path, issue.message, at_key);
    }
    return resolved;
  }

  static nlohmann::json resolve_defaults(const ParamSchema& schema) {
    std::vector<ParamIssue> ignored;
    return resolve_params(schema, nullptr, &ignored);
  }

  std::vector<TaskSpec> tasks(const nlohmann::json& t) {
    std::vector<TaskSpec> result;
    if (t.is_null()) return result;
    if (!t.is_array()) {
      tree_.error("tasks", "expected a list of tasks, got " + describe(t));
      return result;
    }
    for (std::size_t i = 0; i < t.size(); ++i) {
      std::string path = detail::join_index("tasks", i);
      const auto& task = t[i];
      if (!task.is_object() || task.size() != 1) {
        tree_.error(path, "expected a task as a one-key mapping, e.g. '- edit: { shape: car-03, handle: "
                          "\"wheel-front-left:radial\", set: { r: \"+20%\" } }' or '- alter: { shape: car-05 }'");
        continue;
      }
      const std::string kind = task.begin().key();
      const std::string task_path = detail::join_key(path, kind);
      if (std::find(kTaskKinds.begin(), kTaskKinds.end(), kind) == kTaskKinds.end()) {
        tree_.error(task_path, "unknown task kind '" + kind + "'" + did_you_mean(kind, kTaskKinds) +
                                   "; task kinds: " + join(kTaskKinds), true);
        continue;
      }
      TaskSpec spec;
      spec.task.kind = kind == "edit"        ? TaskKind::Edit
                       : kind == "alter"     ? TaskKind::Alter
                       : kind == "semantic"  ? TaskKind::Semantic
                       : kind == "co-deform" ? TaskKind::CoDeform
                       : kind == "reconstruct" ? TaskKind::Reconstruct
                                             : TaskKind::StyleTransfer;
      spec.task.index = static_cast<int>(i);
      spec.source = task;
      spec.where = tree_.location(task_path);
      bool ok = false;
      if (spec.task.kind == TaskKind::Semantic) {
        ok = semantic_task_body(task.begin().value(), task_path, &spec);
      } else if (spec.task.kind == TaskKind::StyleTransfer) {
        ok = style_transfer_body(task.begin().value(), task_path, &spec);
      } else if (spec.task.kind == TaskKind::Reconstruct) {
        ok = reconstruct_body(task.begin().value(), task_path, &spec);
      } else {
        ok = task_body(task.begin().value(), task_path, kind, &spec.task);
      }
      if (ok) result.push_back(spec);
    }
    return result;
  }

  // `{ shape: S, handle: H, set: {...} }`, `{ shape: S, edits: [ { handle, set }, ... ] }`, and
  // for alter also `{ shape: S }`. False when something was reported.
  bool task_body(const nlohmann::json& body, const std::string& path, const std::string& kind, EditTask* task) {
    const bool edit_kind = kind == "edit" || kind == "co-deform";
    const std::string example = edit_kind ? "{ shape: car-03, handle: \"wheel-front-left:radial\", set: { r: \"+20%\" } }"
                                          : "{ shape: car-05 }";
    if (!expect_object(body, path, example)) return false;
    const std::size_t before = tree_.diagnostics().size();
    check_keys(body, path, kTaskKeys);
    if (!body.contains("shape")) {
      tree_.error(path, "missing 'shape': the id of the model to " + (kind == "co-deform" ? std::string("edit") : kind) +
                            ", e.g. 'shape: car-03'");
    } else if (!body["shape"].is_string() || body["shape"].get<std::string>().empty()) {
      tree_.error(detail::join_key(path, "shape"), "expected a model id such as car-03, got " + describe(body["shape"]));
    } else {
      task->shape_id = body["shape"].get<std::string>();
    }
    const bool single = body.contains("handle") || body.contains("set") || body.contains("silhouette");
    if (single && body.contains("edits")) {
      tree_.error(detail::join_key(path, "edits"), "give either 'handle' and 'set' (one edit) or 'edits' (a list), not both",
                  true);
    } else if (single) {
      Edit e;
      if (edit_body(body, path, &e)) task->edits.push_back(e);
    } else if (body.contains("edits")) {
      const auto& list = body["edits"];
      const std::string list_path = detail::join_key(path, "edits");
      if (!list.is_array() || list.empty()) {
        tree_.error(list_path, "expected a non-empty list of edits, e.g. '[ { handle: \"body:+x\", set: { sx: \"+10%\" } } ]', got " +
                                   describe(list));
      } else {
        for (std::size_t k = 0; k < list.size(); ++k) {
          const std::string edit_path = detail::join_index(list_path, k);
          if (!expect_object(list[k], edit_path, "{ handle: NAME, set: { DOF: VALUE } }")) continue;
          check_keys(list[k], edit_path, kEditKeys);
          Edit e;
          if (edit_body(list[k], edit_path, &e)) task->edits.push_back(e);
        }
      }
    } else if (edit_kind) {
      tree_.error(path, "missing the edit: add 'handle: NAME' and 'set: { DOF: VALUE }', or 'edits: [ ... ]'");
    }
    if (kind == "alter") {
      for (std::size_t k = 0; k < task->edits.size(); ++k) {
        if (!task->edits[k].silhouette) continue;
        const std::string at = body.contains("edits") ? detail::join_index(detail::join_key(path, "edits"), k) : path;
        tree_.error(detail::join_key(at, "silhouette"),
                    "a silhouette is a free-form edit of one handle; use it in an 'edit' task, not in 'alter'", true);
      }
    }
    if (body.contains("propagate")) {
      const std::string key_path = detail::join_key(path, "propagate");
      if (kind != "edit" && kind != "co-deform") {
        tree_.error(key_path, "only 'edit' and 'co-deform' tasks may leave out the propagation", true);
      } else if (!body["propagate"].is_boolean()) {
        tree_.error(key_path, "expected true or false, got " + describe(body["propagate"]));
      } else {
        task->propagate = body["propagate"].get<bool>();
      }
    }
    for (Edit& e : task->edits) e.shape_id = task->shape_id;
    return tree_.diagnostics().size() == before;
  }

  // handle + set of one edit. False when something was reported.
  bool edit_body(const nlohmann::json& body, const std::string& path, Edit* edit) {
    bool ok = true;
    if (!body.contains("handle")) {
      tree_.error(path, "missing 'handle': a handle name or glob, e.g. 'handle: \"wheel-front-*:radial\"'");
      ok = false;
    } else if (!body["handle"].is_string() || body["handle"].get<std::string>().empty()) {
      tree_.error(detail::join_key(path, "handle"), "expected a handle name or glob, got " + describe(body["handle"]));
      ok = false;
    } else {
      edit->handle = body["handle"].get<std::string>();
    }
    if (body.contains("silhouette")) {
      Silhouette silhouette;
      if (silhouette_body(body["silhouette"], detail::join_key(path, "silhouette"), &silhouette)) {
        edit->silhouette = silhouette;
      } else {
        ok = false;
      }
      if (!body.contains("set")) return ok;
    }
    const std::string set_path = detail::join_key(path, "set");
    if (!body.contains("set")) {
      tree_.error(path, "missing 'set': the DOF values, e.g. 'set: { r: \"+20%\", tx: 0.3 }' (or a free-form edit, "
                        "'silhouette: { view: side, points: [[0, 0], [0.5, 0.1], [1, 0]] }')");
      return false;
    }
    const auto& set = body["set"];
    if (!set.is_object() || set.empty()) {
      tree_.error(set_path, "expected a mapping of DOF values, e.g. '{ r: \"+20%\", tx: 0.3 }', got " + describe(set));
      return false;
    }
    std::vector<std::string> dofs;
    for (int k = 0; k < kDofCount; ++k) dofs.push_back(to_string(static_cast<Dof>(k)));
    for (const auto& [name, value] : set.items()) {
      const std::string value_path = detail::join_key(set_path, name);
      if (std::find(dofs.begin(), dofs.end(), name) == dofs.end()) {
        tree_.error(value_path, "unknown DOF '" + name + "'" + did_you_mean(name, dofs) + "; DOFs: " + join(dofs), true);
        ok = false;
        continue;
      }
      try {
        edit->targets.push_back(parse_dof_target(dof_from_string(name), value));
      } catch (const InputError& e) {
        tree_.error(value_path, e.message());
        ok = false;
      }
    }
    return ok;
  }

  // `{ view: side, points: [[u, v], ...], space: handle, outline: upper, far_side: stay }`, checked
  // as check_silhouette does, each problem at its key. False when something was reported.
  bool silhouette_body(const nlohmann::json& body, const std::string& path, Silhouette* out) {
    if (!expect_object(body, path, "{ view: side, points: [[0, 0], [0.5, 0.1], [1, 0]], space: handle }")) return false;
    const std::size_t before = tree_.diagnostics().size();
    check_keys(body, path, kSilhouetteKeys);
    auto choice = [&](const char* key, const std::vector<std::string>& names, std::string* value) {
      if (!body.contains(key)) return;
      const std::string key_path = detail::join_key(path, key);
      const auto& v = body[key];
      if (!v.is_string() || std::find(names.begin(), names.end(), v.get<std::string>()) == names.end()) {
        const std::string given = v.is_string() ? v.get<std::string>() : describe(v);
        tree_.error(key_path, "expected one of " + join(names) + ", got '" + given + "'" +
                                  (v.is_string() ? did_you_mean(given, names) : std::string()));
        return;
      }
      *value = v.get<std::string>();
    };
    if (!body.contains("view")) {
      tree_.error(path, "missing 'view': side ((u, v) = (z, y)), top ((z, x)) or front ((x, y))");
    } else {
      choice("view", {"side", "top", "front"}, &out->view);
    }
    choice("space", {"handle", "model"}, &out->space);
    choice("outline", {"upper", "lower"}, &out->outline);
    choice("far_side", {"stay", "follow"}, &out->far_side);
    const std::string points_path = detail::join_key(path, "points");
    if (!body.contains("points")) {
      tree_.error(path, "missing 'points': the polyline as [[u, v], ...], e.g. [[0, 0], [0.5, 0.1], [1, 0]]");
    } else if (!body["points"].is_array() || body["points"].size() < 2) {
      tree_.error(points_path, "expected at least 2 points [u, v], e.g. [[0, 0], [0.5, 0.1], [1, 0]], got " +
                                   describe(body["points"]));
    } else {
      const auto& points = body["points"];
      for (std::size_t k = 0; k < points.size(); ++k) {
        const std::string point_path = detail::join_index(points_path, k);
        const auto& p = points[k];
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
          tree_.error(point_path, "expected a point [u, v] of two numbers, got " + describe(p));
          continue;
        }
        const std::array<double, 2> q = {p[0].get<double>(), p[1].get<double>()};
        if (!std::isfinite(q[0]) || !std::isfinite(q[1])) {
          tree_.error(point_path, "the point is not finite");
          continue;
        }
        if (!out->points.empty() && !(q[0] > out->points.back()[0])) {
          tree_.error(point_path, "u must increase strictly along the polyline (the outline is a function of u): " +
                                      format_number(q[0]) + " follows " + format_number(out->points.back()[0]));
        }
        out->points.push_back(q);
      }
    }
    return tree_.diagnostics().size() == before;
  }

  // `semantic: { NAME: "HANDLE DOF", ... }` (HS19 §3): names bound to handle DOFs.
  std::vector<SemanticParameter> semantic(const nlohmann::json& s) {
    std::vector<SemanticParameter> result;
    if (s.is_null()) return result;
    if (!expect_object(s, "semantic", "{ front-wheel.radius: \"wheel-front-left:radial r\" }")) return result;
    static const std::regex name_re("[A-Za-z0-9][A-Za-z0-9._-]*");
    std::vector<std::string> dofs;
    for (int k = 0; k < kDofCount; ++k) dofs.push_back(to_string(static_cast<Dof>(k)));
    for (const auto& [name, value] : s.items()) {
      const std::string path = detail::join_key("semantic", name);
      if (!std::regex_match(name, name_re)) {
        tree_.error(path, "a semantic parameter's name is made of letters, digits, '.', '_' and '-', e.g. "
                          "'front-wheel.radius'", true);
        continue;
      }
      const std::string example = "e.g. '" + name + ": \"wheel-front-left:radial r\"' (a handle name or glob, a space, a DOF)";
      if (!value.is_string()) {
        tree_.error(path, "expected the handle and DOF the parameter is bound to, " + example + ", got " + describe(value));
        continue;
      }
      const std::string text = value.get<std::string>();
      const auto last = text.find_last_not_of(" \t");
      const auto space = last == std::string::npos ? std::string::npos : text.find_last_of(" \t", last);
      const auto handle_end = space == std::string::npos ? std::string::npos : text.find_last_not_of(" \t", space);
      if (space == std::string::npos || handle_end == std::string::npos) {
        tree_.error(path, "expected 'HANDLE DOF', " + example + ", got " + describe(value));
        continue;
      }
      const auto handle_begin = text.find_first_not_of(" \t");
      SemanticParameter parameter;
      parameter.name = name;
      parameter.handle = text.substr(handle_begin, handle_end + 1 - handle_begin);
      parameter.dof = text.substr(space + 1, last - space);
      parameter.where = tree_.location(path);
      if (std::find(dofs.begin(), dofs.end(), parameter.dof) == dofs.end()) {
        tree_.error(path, "unknown DOF '" + parameter.dof + "'" + did_you_mean(parameter.dof, dofs) + "; DOFs: " + join(dofs));
        continue;
      }
      result.push_back(parameter);
    }
    std::sort(result.begin(), result.end(),
              [](const SemanticParameter& a, const SemanticParameter& b) { return a.name < b.name; });
    return result;
  }

  // `{ shape: S, set: { NAME: VALUE, ... } }`: semantic parameters changed, as edits of the DOFs
  // they are bound to, one edit per handle. False when something was reported.
  bool semantic_task_body(const nlohmann::json& body, const std::string& path, TaskSpec* spec) {
    if (!expect_object(body, path, "{ shape: scooter-03, set: { front-wheel.radius: \"+34%\" } }")) return false;
    const std::size_t before = tree_.diagnostics().size();
    check_keys(body, path, kSemanticTaskKeys);
    EditTask& task = spec->task;
    if (!body.contains("shape")) {
      tree_.error(path, "missing 'shape': the id of the model to edit, e.g. 'shape: scooter-03'");
    } else if (!body["shape"].is_string() || body["shape"].get<std::string>().empty()) {
      tree_.error(detail::join_key(path, "shape"), "expected a model id such as scooter-03, got " + describe(body["shape"]));
    } else {
      task.shape_id = body["shape"].get<std::string>();
    }
    std::vector<std::string> names;
    for (const SemanticParameter& s : semantic_) names.push_back(s.name);
    const std::string set_path = detail::join_key(path, "set");
    if (!body.contains("set")) {
      tree_.error(path, "missing 'set': semantic parameter -> value, e.g. 'set: { front-wheel.radius: \"+34%\" }'");
    } else if (!body["set"].is_object() || body["set"].empty()) {
      tree_.error(set_path, "expected a mapping of semantic parameters to values, e.g. '{ front-wheel.radius: \"+34%\" }', got " +
                                describe(body["set"]));
    } else if (semantic_.empty()) {
      tree_.error(set_path, "the pipeline declares no semantic parameters; add a top-level 'semantic:' mapping, e.g. "
                            "'semantic: { front-wheel.radius: \"wheel-front-left:radial r\" }'");
    } else {
      for (const auto& item : body["set"].items()) {
        // Named copies, not structured bindings: C++17 lambdas cannot capture bindings.
        const std::string name = item.key();
        const auto& value = item.value();
        const std::string value_path = detail::join_key(set_path, name);
        auto it = std::find_if(semantic_.begin(), semantic_.end(), [&](const SemanticParameter& s) { return s.name == name; });
        if (it == semantic_.end()) {
          tree_.error(value_path, "unknown semantic parameter '" + name + "'" + did_you_mean(name, names) +
                                      "; the pipeline's semantic parameters: " + join(names), true);
          continue;
        }
        DofTarget target;
        try {
          target = parse_dof_target(dof_from_string(it->dof), value);
        } catch (const InputError& e) {
          tree_.error(value_path, e.message());
          continue;
        }
        spec->semantic.push_back(name);
        auto edit = std::find_if(task.edits.begin(), task.edits.end(), [&](const Edit& e) { return e.handle == it->handle; });
        if (edit == task.edits.end()) {
          Edit e;
          e.shape_id = task.shape_id;
          e.handle = it->handle;
          task.edits.push_back(e);
          edit = task.edits.end() - 1;
        }
        for (const DofTarget& t : edit->targets) {
          if (t.dof == target.dof) {
            tree_.error(value_path, "semantic parameter '" + name + "' sets " + it->handle + " " + it->dof +
                                        ", which another parameter of this task already sets; set one of them");
          }
        }
        edit->targets.push_back(target);
      }
    }
    return tree_.diagnostics().size() == before;
  }

  // `{ shape: S, target: { run: DIR } }`: DIR (relative to the working directory) is a previous
  // run's folder, whose handles.json is the target collection's handle model; it is read when the
  // task runs. False when something was reported.
  bool style_transfer_body(const nlohmann::json& body, const std::string& path, TaskSpec* spec) {
    if (!expect_object(body, path, "{ shape: car-03, target: { run: out/other-cars } }")) return false;
    const std::size_t before = tree_.diagnostics().size();
    check_keys(body, path, kStyleTransferKeys);
    if (!body.contains("shape")) {
      tree_.error(path, "missing 'shape': the id of the model to restyle, e.g. 'shape: car-03'");
    } else if (!body["shape"].is_string() || body["shape"].get<std::string>().empty()) {
      tree_.error(detail::join_key(path, "shape"), "expected a model id such as car-03, got " + describe(body["shape"]));
    } else {
      spec->task.shape_id = body["shape"].get<std::string>();
    }
    const std::string target_path = detail::join_key(path, "target");
    if (!body.contains("target")) {
      tree_.error(path, "missing 'target': the collection whose style the model takes, as a previous run's folder, "
                        "e.g. 'target: { run: out/other-cars }'");
    } else if (expect_object(body["target"], target_path, "{ run: out/other-cars }")) {
      const nlohmann::json& target = body["target"];
      check_keys(target, target_path, kStyleTargetKeys);
      const std::string run_path = detail::join_key(target_path, "run");
      if (!target.contains("run")) {
        tree_.error(target_path, "missing 'run': the folder of a run that learned the target collection's handles "
                                 "(it holds handles.json)");
      } else if (!target["run"].is_string() || target["run"].get<std::string>().empty()) {
        tree_.error(run_path, "expected a run folder, got " + describe(target["run"]));
      } else {
        // Read when the task runs: the target's run may come before this one in a script.
        spec->style_target_run = fs::absolute(target["run"].get<std::string>()).lexically_normal().string();
      }
    }
    if (body.contains("transfer")) {
      choice(body["transfer"], detail::join_key(path, "transfer"), {"standing", "likelihood"}, &spec->style_transfer);
    }
    return tree_.diagnostics().size() == before;
  }

  // `{ shape: S, segment: NAME }`: the component of S to replace. False when something was reported.
  bool reconstruct_body(const nlohmann::json& body, const std::string& path, TaskSpec* spec) {
    if (!expect_object(body, path, "{ shape: car-03, segment: wheel-front-left }")) return false;
    const std::size_t before = tree_.diagnostics().size();
    check_keys(body, path, kReconstructKeys);
    if (!body.contains("shape")) {
      tree_.error(path, "missing 'shape': the id of the model whose component is replaced, e.g. 'shape: car-03'");
    } else if (!body["shape"].is_string() || body["shape"].get<std::string>().empty()) {
      tree_.error(detail::join_key(path, "shape"), "expected a model id such as car-03, got " + describe(body["shape"]));
    } else {
      spec->task.shape_id = body["shape"].get<std::string>();
    }
    if (!body.contains("segment")) {
      tree_.error(path, "missing 'segment': the component to replace, a segment name of segmentation.json, e.g. "
                        "'segment: wheel-front-left'");
    } else if (!body["segment"].is_string() || body["segment"].get<std::string>().empty()) {
      tree_.error(detail::join_key(path, "segment"), "expected a segment name, got " + describe(body["segment"]));
    } else {
      spec->reconstruct_segment = body["segment"].get<std::string>();
    }
    return tree_.diagnostics().size() == before;
  }

  void output(const nlohmann::json& o, OutputSpec* spec) {
    if (!expect_object(o, "output", "{ dir: out/run, segments: true, format: obj, cache: off }")) return;
    check_keys(o, "output", kOutputKeys);
    if (o.contains("dir")) {
      const auto& v = o["dir"];
      if (!v.is_string() || v.get<std::string>().empty()) {
        tree_.error("output.dir", "expected a folder path, got " + describe(v));
      } else {
        spec->dir = fs::absolute(v.get<std::string>()).lexically_normal().string();
      }
    }
    if (o.contains("segments")) {
      if (!o["segments"].is_boolean()) {
        tree_.error("output.segments", "expected true or false, got " + describe(o["segments"]));
      } else {
        spec->segments = o["segments"].get<bool>();
      }
    }
    if (o.contains("format")) choice(o["format"], "output.format", kOutputFormats, &spec->format);
    if (o.contains("cache")) {
      const auto& v = o["cache"];
      if (!v.is_string() || v.get<std::string>().empty()) {
        tree_.error("output.cache", "expected a folder path or off, got " + describe(v));
      } else {
        const std::string text = v.get<std::string>();
        spec->cache = text == "off" ? text : fs::absolute(text).lexically_normal().string();
      }
    }
  }

  detail::YamlTree& tree_;
  const PluginHost& host_;
  std::string file_;
  nlohmann::json seeds_ = resolve_defaults(seed_options_schema());
  nlohmann::json learn_ = resolve_defaults(learn_options_schema());
  nlohmann::json propagation_ = resolve_defaults(propagation_options_schema());
  std::vector<SemanticParameter> semantic_;
};

}  // namespace

const StageSpec* Pipeline::stage(StageKind kind) const {
  for (const StageSpec& s : stages) {
    if (s.kind == kind) return &s;
  }
  return nullptr;
}

ParamSchema seed_options_schema() {
  SeedOptions defaults;
  ParamSchema schema;
  schema.add_double("distance_factor", defaults.distance_factor,
                    "YK14 Eq. 1 rule: surfaces join a seed when D_IJ <= factor * sqrt(2 Area(I) + 2 Area(J))", 1e-6, 10.0);
  schema.add_int("samples_per_surface", defaults.samples_per_surface, "points sampled on each surface for D_IJ", 8,
                 100000, "points");
  schema.add_int("curvature_bins", defaults.curvature_bins, "bins of the normal-curvature histogram (YK14: 16)", 3, 256,
                 "bins");
  schema.add_enum("partners", "auto", {"auto", "all", "nearest"},
                  "abstractions of a segment name compared by Eq. 1: all pairs, each with its partner_count nearest "
                  "by segment-box dimensions, or auto (all up to all_partners_up_to abstractions, nearest beyond)");
  schema.add_int("partner_count", defaults.partner_count,
                 "nearest abstractions (by segment-box dimensions) each abstraction is compared with", 1, 100000,
                 "abstractions");
  schema.add_int("all_partners_up_to", defaults.all_partners_up_to,
                 "partners auto: segment names with at most this many abstractions compare all pairs", 1, 100000000,
                 "abstractions");
  return schema;
}

Pipeline load_pipeline(const std::string& file, const std::vector<std::string>& overrides, const PluginHost& host) {
  const std::string text = detail::read_yaml_file(file, "pipeline");
  detail::YamlTree tree(file, text);
  if (!tree.diagnostics().empty()) throw PipelineError(tree.diagnostics());
  for (const std::string& o : overrides) tree.apply_override(o);
  Validator validator(tree, host, file);
  Pipeline pipeline = validator.run();
  if (!tree.diagnostics().empty()) throw PipelineError(tree.diagnostics());
  return pipeline;
}

nlohmann::json to_json(const Pipeline& p) {
  nlohmann::json collection;
  if (!p.collection.generate.empty()) {
    collection = {{"generate", p.collection.generate},
                  {"count", p.collection.count},
                  {"seed", p.collection.seed},
                  {"density", p.collection.density}};
    if (!p.collection.parameters.empty()) {
      nlohmann::json parameters = nlohmann::json::object();
      for (const auto& [name, d] : p.collection.parameters) parameters[name] = {{"mean", d.mean}, {"std", d.std}};
      collection["parameters"] = parameters;
    }
  } else {
    collection = {{"path", p.collection.path}, {"labels", p.collection.labels}};
  }
  nlohmann::json stages = nlohmann::json::object();
  for (const StageSpec& s : p.stages) {
    stages[to_string(s.kind)] = {{"plugin", s.plugin}, {"params", s.params}};
    if (s.time_limit_seconds > 0) stages[to_string(s.kind)]["time_limit"] = s.time_limit_seconds;
  }
  if (p.stage(StageKind::Cluster) != nullptr) {
    stages["seeds"] = p.seeds;
    stages["learn"] = p.learn;
  }
  if (p.stage(StageKind::Propagate) != nullptr) stages["propagation"] = p.propagation;
  nlohmann::json tasks = nlohmann::json::array();
  for (const TaskSpec& t : p.tasks) tasks.push_back(t.source);
  nlohmann::json semantic = nlohmann::json::object();
  for (const SemanticParameter& s : p.semantic) semantic[s.name] = s.handle + " " + s.dof;
  nlohmann::json output = {{"dir", p.output.dir}, {"segments", p.output.segments}, {"format", p.output.format}};
  if (!p.output.cache.empty()) output["cache"] = p.output.cache;
  nlohmann::json result = {{"version", p.version},
                            {"name", p.name},
                            {"seed", p.seed},
                            {"collection", collection},
                            {"stages", stages},
                            {"tasks", tasks},
                            {"output", output}};
  if (!p.semantic.empty()) result["semantic"] = semantic;
  return result;
}

}  // namespace cohandle
