#include "cohandle/editor/editor_model.h"

#include <filesystem>
#include <mutex>
#include <system_error>

#include <stdlib.h>

#include "cohandle/error.h"
#include "cohandle/plugin/plugin_host.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

const StageSpec& required_stage(const Pipeline& pipeline, StageKind kind) {
  const StageSpec* spec = pipeline.stage(kind);
  if (spec == nullptr) {
    throw InputError("cohandle serve needs a '" + to_string(kind) + "' stage in the pipeline; add one under stages: (e.g. " +
                         (kind == StageKind::Deform      ? std::string("deform: { plugin: influence }")
                          : kind == StageKind::Propagate ? std::string("propagate: { plugin: lp }")
                                                         : std::string("cluster: { plugin: constrained-mean-shift }")) +
                         ", docs/pipelines.md)",
                     {pipeline.file});
  }
  return *spec;
}

// A temporary folder of our own for the run's files, removed when it goes out of scope.
struct ScratchFolder {
  fs::path path;
  ScratchFolder() {
    std::string pattern = (fs::temp_directory_path() / "cohandle-serve-XXXXXX").string();
    if (mkdtemp(pattern.data()) == nullptr) {
      throw InputError("cannot make a temporary folder; set TMPDIR to a writable folder", {pattern});
    }
    path = pattern;
  }
  ~ScratchFolder() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

std::shared_ptr<const EditorModel> make_editor_model(const Pipeline& pipeline, PluginHost& host,
                                                     const EditorModelOptions& options) {
  required_stage(pipeline, StageKind::Cluster);
  const StageSpec propagate = required_stage(pipeline, StageKind::Propagate);
  const StageSpec deform = required_stage(pipeline, StageKind::Deform);

  // The analysis only: the editor's edits replace the pipeline's tasks.
  Pipeline analysis_only = pipeline;
  analysis_only.tasks.clear();
  analysis_only.output.segments = false;
  ScratchFolder scratch;
  RunOptions run;
  run.out_dir = (scratch.path / "run").string();
  run.threads = options.threads;
  run.quiet = options.quiet;
  run.cache_dir = options.cache_dir;
  auto model = std::make_shared<EditorModel>();
  run.analysis = &model->analysis;
  run_pipeline(analysis_only, host, run);

  model->pipeline_name = pipeline.name;
  for (const SemanticParameter& p : pipeline.semantic) {
    model->semantic.push_back({{"name", p.name}, {"handle", p.handle}, {"dof", p.dof}});
  }
  for (const Shape& s : model->analysis.collection.shapes) model->shape_ids.push_back(s.id);
  model->propagate_plugin = propagate.plugin;
  model->deform_plugin = deform.plugin;
  model->propagation = propagation_options_from_json(pipeline.propagation);
  model->seed = model->propagation.seed < 0 ? pipeline.seed : static_cast<unsigned long long>(model->propagation.seed);

  // PluginHost loads libraries lazily: one stage at a time.
  auto lock = std::make_shared<std::mutex>();
  PluginHost* h = &host;
  model->make_propagator = [h, lock, propagate] {
    std::lock_guard<std::mutex> guard(*lock);
    auto stage = std::dynamic_pointer_cast<Propagator>(h->create(StageKind::Propagate, propagate.plugin, propagate.params));
    if (!stage) throw PluginError(propagate.plugin, propagate.plugin, "the created object is not a propagate stage");
    return stage;
  };
  model->make_deformer = [h, lock, deform] {
    std::lock_guard<std::mutex> guard(*lock);
    auto stage = std::dynamic_pointer_cast<Deformer>(h->create(StageKind::Deform, deform.plugin, deform.params));
    if (!stage) throw PluginError(deform.plugin, deform.plugin, "the created object is not a deform stage");
    return stage;
  };
  return model;
}

}  // namespace cohandle
