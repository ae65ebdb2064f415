#pragma once
// Pipeline: a validated, fully resolved pipeline description (docs/pipelines.md).
//
// load_pipeline reads the YAML file, applies `--set` overrides, and validates the whole
// pipeline — every key, every stage's plugin and parameters — before anything runs. Every
// problem found is reported at once, as a PipelineError whose diagnostics point into the file.
#include <string>
#include <vector>

#include <map>
#include <nlohmann/json.hpp>

#include "cohandle/generate/generator.h"
#include "cohandle/params/param_schema.h"
#include "cohandle/pipeline/diagnostics.h"
#include "cohandle/propagate/plan_task.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

class PluginHost;

struct CollectionSpec {
  // Exactly one source: a built-in generated family, or a folder of mesh files.
  std::string generate;           ///< family name, or empty
  int count = 10;                 ///< generate only: models to make
  unsigned long long seed = 1;    ///< generate only
  double density = 1.0;           ///< generate only: tessellation multiplier
  /// generate only: changed distributions of independent parameters (`parameters:`,
  /// docs/generator.md "Changed distributions"); empty: the family's own.
  std::map<std::string, ParameterDistribution> parameters;
  std::string path;               ///< folder, absolute (resolved against the pipeline's folder)
  std::string labels = "auto";    ///< auto | obj-groups | gltf-nodes | label-files | none
};

struct StageSpec {
  StageKind kind = StageKind::Segment;
  std::string plugin;     ///< the stage's name among the plugins' stages, e.g. "given-labels"
  nlohmann::json params;  ///< validated, every default filled in
  /// `time_limit`: seconds one call of the stage may take (a shape, a task, or the whole stage
  /// for collection-wide stages); 0: no limit (docs/reliability.md, "Plugin faults").
  double time_limit_seconds = 0;
};

/// One entry of `tasks:` (docs/pipelines.md): an edit (YK14 Eq. 4) or an alteration (Eq. 6).
/// Its edits are checked for form when the pipeline loads; whether the model, handles and DOFs
/// exist is checked once the handle model is learned.
struct TaskSpec {
  EditTask task;          ///< kind, index, model, edits
  nlohmann::json source;  ///< the task as written (`{ edit: { ... } }`), for resolved.yaml
  SourceLocation where;   ///< its place in the pipeline file, for later errors
  /// A `semantic` task: the semantic parameters it sets, in the order of `set` (names of
  /// Pipeline::semantic); their edits are task.edits, grouped by handle.
  std::vector<std::string> semantic;
  /// A `style-transfer` task: the run folder (absolute) whose handles.json holds the target
  /// collection's handle model.
  std::string style_target_run;
  /// A `style-transfer` task's `transfer`: "standing" (default: the model keeps its standing
  /// within its collection) or "likelihood" (YK14 Eq. 6 as written; transfer_statistics).
  std::string style_transfer = "standing";
  /// A `reconstruct` task: the segment (component) of its model to replace.
  std::string reconstruct_segment;
};

/// One entry of the top-level `semantic:` mapping (HS19 §3, docs/pipelines.md): a name a user
/// edits by, bound to one DOF of a handle. `semantic: { front-wheel.radius: "wheel-front-left:radial r" }`
/// gives name "front-wheel.radius", handle "wheel-front-left:radial", dof "r". The handle is a
/// handle name or glob of the learned model; it is checked once the model is learned.
struct SemanticParameter {
  std::string name;
  std::string handle;
  std::string dof;
  SourceLocation where;  ///< the binding's place in the pipeline file
};

struct OutputSpec {
  std::string dir;              ///< absolute; default "out/<name>" under the working directory
  bool segments = true;         ///< write one mesh per segment of each shape
  std::string format = "obj";   ///< obj | ply | glb, for written meshes
  /// The stage cache folder (absolute) or "off"; empty: not set, `cohandle run` then uses
  /// COHANDLE_CACHE_DIR or the default (docs/cache.md). --cache / --no-cache override it.
  std::string cache;
};

struct Pipeline {
  std::string file;  ///< the YAML file it came from
  int version = 1;
  std::string name;
  unsigned long long seed = 1;
  CollectionSpec collection;
  std::vector<StageSpec> stages;  ///< plugin stages, in run order
  nlohmann::json seeds;  ///< SeedOptions keys (stages.seeds), every default filled in; used when a cluster stage runs
  nlohmann::json learn;  ///< LearnOptions keys (stages.learn), every default filled in; used when a cluster stage runs
  /// PropagationOptions keys (stages.propagation), every default filled in; used by the tasks.
  nlohmann::json propagation;
  std::vector<TaskSpec> tasks;  ///< in file order; TaskSpec::task.index is the position
  /// Also spelled Pipeline::SemanticParameter.
  using SemanticParameter = cohandle::SemanticParameter;
  /// The semantic parameters (`semantic:`), sorted by name.
  std::vector<SemanticParameter> semantic;
  OutputSpec output;

  /// The plugin stage of `kind`, or nullptr.
  COHANDLE_EXPORT const StageSpec* stage(StageKind kind) const;
};

/// `overrides` are "key.path=value" strings (value in YAML syntax). Throws PipelineError (an
/// InputError) with every problem found, or InputError when the file cannot be read.
COHANDLE_EXPORT Pipeline load_pipeline(const std::string& file, const std::vector<std::string>& overrides,
                                       const PluginHost& host);

/// The resolved pipeline as JSON, with every default filled in (written as resolved.yaml).
COHANDLE_EXPORT nlohmann::json to_json(const Pipeline& pipeline);
/// The same, as YAML text.
COHANDLE_EXPORT std::string to_yaml(const Pipeline& pipeline);

/// The parameters of the core `stages.seeds` step (YK14 §4.2 seed clusters and features).
COHANDLE_EXPORT ParamSchema seed_options_schema();

/// The JSON Schema (draft-07) of pipeline files, including every installed plugin's parameters.
COHANDLE_EXPORT nlohmann::json pipeline_json_schema(const PluginHost& host);

}  // namespace cohandle
