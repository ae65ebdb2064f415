#include "cohandle/pipeline/run_pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include <cerrno>
#include <csignal>
#include <unistd.h>

#include <Eigen/Geometry>

#include "cohandle/core/parallel.h"
#include "cohandle/core/progress.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/learn/cluster_metrics.h"
#include "cohandle/learn/coupling_recall.h"
#include "cohandle/learn/learn_handles.h"
#include "cohandle/learn/seed_clusters.h"
#include "cohandle/learn/surface_truth.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/clusterer.h"
#include "cohandle/stages/propagator.h"
#include "cohandle/stages/segmenter.h"
#include "cohandle/deform/contact_gap.h"
#include "cohandle/deform/deform_request.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/handle_motions.h"
#include "cohandle/stages/deformer.h"
#include "cohandle/propagate/plan_task.h"
#include "cohandle/propagate/propagation_options.h"
#include "cohandle/version.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.flush();
  if (!out) throw InputError("cannot write (disk full or folder not writable?)", {path.string()});
}

// A segmenter's result is checked before anything uses it: a plugin bug must not turn into
// an out-of-range access later.
void check_segmentation(const Segmentation& s, const Collection& c, const std::string& plugin) {
  auto fail = [&](const std::string& why) {
    throw PluginError(plugin, "segment", "returned a malformed segmentation: " + why);
  };
  if (s.shapes.size() != c.shapes.size()) {
    fail(std::to_string(s.shapes.size()) + " shapes for a collection of " + std::to_string(c.shapes.size()));
  }
  const int names = static_cast<int>(s.segment_names.size());
  for (std::size_t i = 0; i < c.shapes.size(); ++i) {
    const auto& labels = s.shapes[i].face_segment;
    if (labels.size() != static_cast<std::size_t>(c.shapes[i].mesh.F.rows())) {
      fail("shape '" + c.shapes[i].id + "' has " + std::to_string(labels.size()) + " labels for " +
           std::to_string(c.shapes[i].mesh.F.rows()) + " faces");
    }
    for (int l : labels) {
      if (l < 0 || l >= names) fail("shape '" + c.shapes[i].id + "' has segment index " + std::to_string(l));
    }
  }
  for (const auto& [a, b] : s.symmetric_pairs) {
    if (a < 0 || a >= names || b < 0 || b >= names) fail("symmetric pair refers to a missing segment");
  }
}

// The sub-mesh of `faces` of `mesh`, with only the vertices they use, in original coordinates.
Mesh extract(const Shape& shape, const std::vector<int>& faces, const std::string& label) {
  std::map<int, int> remap;
  Mesh out;
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t k = 0; k < faces.size(); ++k) {
    for (int c = 0; c < 3; ++c) {
      int v = shape.mesh.F(faces[k], c);
      auto it = remap.emplace(v, static_cast<int>(remap.size())).first;
      out.F(static_cast<Eigen::Index>(k), c) = it->second;
    }
  }
  MatrixX3d V(static_cast<Eigen::Index>(remap.size()), 3);
  for (const auto& [old_index, new_index] : remap) V.row(new_index) = shape.mesh.V.row(old_index);
  out.V = to_original(V, shape.frame);
  out.labels.assign(faces.size(), label);
  return out;
}

void write_segments(const Collection& c, const Segmentation& s, const fs::path& folder, const std::string& format,
                    int threads, bool quiet) {
  Progress progress("write segments", c.shapes.size(), quiet);
  parallel_for(c.shapes.size(), threads, [&](std::size_t i) {
    const Shape& shape = c.shapes[i];
    std::map<int, std::vector<int>> faces_of;
    const auto& labels = s.shapes[i].face_segment;
    for (std::size_t f = 0; f < labels.size(); ++f) faces_of[labels[f]].push_back(static_cast<int>(f));
    fs::path dir = folder / shape.id;
    fs::create_directories(dir);
    for (const auto& [segment, faces] : faces_of) {
      const std::string& name = s.segment_names[static_cast<std::size_t>(segment)];
      write_mesh((dir / (name + "." + format)).string(), extract(shape, faces, name));
    }
    progress.advance();
  });
  progress.finish();
}

// Flat, deterministic figures of a segmentation; with ground truth also how well segment names
// agree with the generator's part names.
void segmentation_metrics(const Collection& c, const Segmentation& s, nlohmann::json& metrics) {
  metrics["segment.segments"] = s.segment_names.size();
  metrics["segment.symmetric_pairs"] = s.symmetric_pairs.size();
  double per_shape = 0;
  for (const auto& shape : s.shapes) {
    std::set<int> used(shape.face_segment.begin(), shape.face_segment.end());
    per_shape += static_cast<double>(used.size());
  }
  metrics["segment.segments_per_shape.mean"] = c.shapes.empty() ? 0.0 : per_shape / static_cast<double>(c.shapes.size());
  if (!c.truth) return;
  std::size_t agree = 0, total = 0;
  for (std::size_t i = 0; i < c.shapes.size() && i < c.truth->models.size(); ++i) {
    const auto& truth_faces = c.truth->models[i].face_surface;
    const auto& labels = s.shapes[i].face_segment;
    for (std::size_t f = 0; f < labels.size() && f < truth_faces.size(); ++f) {
      const std::string& surface = c.truth->surface_names.at(static_cast<std::size_t>(truth_faces[f]));
      std::string part = surface.substr(0, surface.find(':'));
      agree += part == s.segment_names[static_cast<std::size_t>(labels[f])] ? 1 : 0;
      ++total;
    }
  }
  metrics["segment.truth_part_agreement"] = total == 0 ? 0.0 : static_cast<double>(agree) / static_cast<double>(total);
}

// The final folder may be replaced only when it is empty or a previous run's.
void check_output_folder(const fs::path& final_dir) {
  std::error_code ec;
  if (!fs::exists(final_dir, ec)) return;
  if (!fs::is_directory(final_dir, ec)) {
    throw InputError("the output path exists and is not a folder; choose another --out", {final_dir.string()});
  }
  if (fs::is_empty(final_dir, ec) || fs::exists(final_dir / "results.json", ec)) return;
  throw InputError("the output folder exists and is not a cohandle run folder (no results.json); choose another "
                   "--out or remove it",
                   {final_dir.string()});
}

// A run killed by a signal cannot clean up after itself; its temporary folder is removed by the
// next run into the same place, once its process is gone.
void remove_stale_work_dirs(const fs::path& final_dir) {
  const std::string prefix = "." + final_dir.filename().string() + ".tmp-";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(final_dir.parent_path(), ec)) {
    std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    std::string digits = name.substr(prefix.size());
    if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    pid_t pid = static_cast<pid_t>(std::stol(digits));
    if (kill(pid, 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
  }
}


// What the stages of one run share.
struct RunState {
  const Pipeline& pipeline;
  PluginHost& host;
  Collection& collection;
  int threads;
  bool quiet;
  nlohmann::json& metrics;
  nlohmann::json& stage_results;
  fs::path work_dir;
  std::vector<std::string> products;
};

StageContext make_context(const RunState& state, Progress& progress) {
  StageContext context;
  context.threads = state.threads;
  context.seed = state.pipeline.seed;
  context.progress = [&progress](std::size_t done, std::size_t total) { progress.update(done, total); };
  return context;
}

template <class Interface>
std::shared_ptr<Interface> create_stage(RunState& state, const StageSpec& spec, std::string* plugin_name) {
  const PluginInfo* plugin = state.host.find_plugin(spec.kind, spec.plugin);
  *plugin_name = plugin ? plugin->name : spec.plugin;
  auto stage = std::dynamic_pointer_cast<Interface>(state.host.create(spec.kind, spec.plugin, spec.params));
  if (!stage) throw PluginError(*plugin_name, spec.plugin, "the created object is not a " + to_string(spec.kind) + " stage");
  return stage;
}

void record_stage(RunState& state, const StageSpec& spec, Clock::time_point start) {
  state.stage_results.push_back({{"stage", to_string(spec.kind)}, {"plugin", spec.plugin}, {"seconds", seconds_since(start)}});
}

// An abstraction from a plugin is checked before the core reads it.
void check_abstraction(const Abstraction& a, const Shape& shape, std::size_t segment_count, const std::string& plugin) {
  auto fail = [&](const std::string& why) {
    throw PluginError(plugin, "abstract", "returned a malformed abstraction of shape '" + shape.id + "': " + why);
  };
  if (a.shape_id != shape.id) fail("shape id '" + a.shape_id + "'");
  const auto faces = static_cast<int>(shape.mesh.F.rows());
  for (const SegmentAbstraction& s : a.segments) {
    if (s.segment < 0 || static_cast<std::size_t>(s.segment) >= segment_count) fail("segment index " + std::to_string(s.segment));
    const auto volume_faces = static_cast<int>(s.volume.F.rows());
    if (volume_faces == 0) fail("empty volume for segment " + std::to_string(s.segment));
    for (Eigen::Index i = 0; i < s.volume.F.size(); ++i) {
      if (s.volume.F.data()[i] < 0 || s.volume.F.data()[i] >= s.volume.V.rows()) fail("volume index out of range");
    }
    if (!s.volume.V.allFinite()) fail("non-finite volume vertex");
    for (const Surface& surface : s.surfaces) {
      for (int f : surface.faces) {
        if (f < 0 || f >= volume_faces) fail("surface '" + surface.name + "' has volume face " + std::to_string(f));
      }
      for (int f : surface.support_faces) {
        if (f < 0 || f >= faces) fail("surface '" + surface.name + "' has support face " + std::to_string(f));
      }
      if (!std::isfinite(surface.area) || !surface.normal.allFinite() || !surface.centroid.allFinite()) {
        fail("surface '" + surface.name + "' has non-finite values");
      }
    }
  }
}

// The volumes of one shape as one mesh, a group per surface, in the file's coordinates.
Mesh abstraction_mesh(const Abstraction& a, const Shape& shape) {
  Mesh out;
  Eigen::Index vertices = 0, faces = 0;
  for (const auto& s : a.segments) {
    vertices += s.volume.V.rows();
    faces += s.volume.F.rows();
  }
  out.V.resize(vertices, 3);
  out.F.resize(faces, 3);
  out.labels.reserve(static_cast<std::size_t>(faces));
  Eigen::Index v0 = 0, f0 = 0;
  for (const auto& s : a.segments) {
    std::vector<std::string> face_name(static_cast<std::size_t>(s.volume.F.rows()), "segment-" + std::to_string(s.segment));
    for (const Surface& surface : s.surfaces) {
      for (int f : surface.faces) face_name[static_cast<std::size_t>(f)] = surface.name;
    }
    out.V.middleRows(v0, s.volume.V.rows()) = to_original(s.volume.V, shape.frame);
    for (Eigen::Index f = 0; f < s.volume.F.rows(); ++f) {
      out.F.row(f0 + f) = s.volume.F.row(f).array() + static_cast<int>(v0);
      out.labels.push_back(face_name[static_cast<std::size_t>(f)]);
    }
    v0 += s.volume.V.rows();
    f0 += s.volume.F.rows();
  }
  return out;
}

void write_abstractions(const RunState& state, const std::vector<Abstraction>& abstractions, const std::string& folder) {
  fs::create_directories(state.work_dir / folder);
  parallel_for(abstractions.size(), state.threads, [&](std::size_t i) {
    const Shape& shape = state.collection.shapes[i];
    write_mesh((state.work_dir / folder / (shape.id + "." + state.pipeline.output.format)).string(),
               abstraction_mesh(abstractions[i], shape));
  });
}

// The task's errors carry its place in the pipeline file; their message names the task.
[[noreturn]] void rethrow_at(const InputError& e, const TaskSpec& spec) { throw InputError(e.message(), spec.where); }

// Models named by tasks are checked as soon as the collection is there, before any stage runs.
void check_task_shapes(const Pipeline& p, const Collection& collection) {
  std::vector<std::string> ids;
  for (const Shape& s : collection.shapes) ids.push_back(s.id);
  for (const TaskSpec& spec : p.tasks) {
    try {
      shape_index(ids, spec.task.shape_id);
    } catch (const InputError& e) {
      rethrow_at(InputError("tasks[" + std::to_string(spec.task.index) + "] (" + to_string(spec.task.kind) + " on '" +
                            spec.task.shape_id + "'): " + e.message()),
                 spec);
    }
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 == 1 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// propagate: every task against the learned model, one edit plan each (docs/propagation.md).
void run_tasks(RunState& state, const HandleModel& model, const Segmentation& segmentation,
               const std::vector<Abstraction>& co_constrained) {
  const Pipeline& p = state.pipeline;
  const StageSpec* spec = p.stage(StageKind::Propagate);
  if (spec == nullptr || p.tasks.empty()) return;
  // deform: each plan applied to its model's original mesh (docs/deformation.md).
  const StageSpec* deform_spec = p.stage(StageKind::Deform);
  std::shared_ptr<Deformer> deformer;
  std::string deform_plugin;
  if (deform_spec != nullptr) deformer = create_stage<Deformer>(state, *deform_spec, &deform_plugin);
  std::map<int, std::unique_ptr<DeformSession>> sessions;  // one per edited model, prepared once
  std::vector<double> deform_seconds;
  double precompute_seconds = 0.0, worst_residual = 0.0, worst_volume_change = 0.0, distortion_sum = 0.0, worst_gap = 0.0;
  long long inverted = 0;
  const auto start = Clock::now();
  const PropagationOptions options = propagation_options_from_json(p.propagation);
  const unsigned long long seed = options.seed < 0 ? p.seed : static_cast<unsigned long long>(options.seed);
  std::string plugin_name;
  auto propagator = create_stage<Propagator>(state, *spec, &plugin_name);
  std::vector<std::string> ids;
  for (const Shape& s : state.collection.shapes) ids.push_back(s.id);
  std::vector<double> seconds;
  std::size_t before = 0, after = 0, after_constrained = 0, converged = 0;
  Progress progress("propagate", p.tasks.size(), state.quiet, "tasks");
  StageContext context = make_context(state, progress);
  context.progress = nullptr;  // a task is one solve; the host counts tasks
  for (const TaskSpec& task : p.tasks) {
    EditPlan plan;
    try {
      plan = plan_task(
          model, ids, task.task, options, seed,
          [&](const PropagationProblem& problem) {
            return call_stage(plugin_name, spec->plugin, [&] { return propagator->solve(problem, context); });
          },
          spec->plugin);
    } catch (const PipelineError&) {
      throw;
    } catch (const InputError& e) {
      rethrow_at(e, task);
    }
    // The user is told when an edit was overridden or went beyond the collection's range (YK14 §4.4).
    if (!state.quiet) {
      for (const std::string& note : plan.notes) {
        if (note.find("overridden") != std::string::npos || note.find("beyond its range") != std::string::npos) {
          std::fprintf(stderr, "note: tasks[%d]: %s\n", task.task.index, note.c_str());
        }
      }
    }
    seconds.push_back(plan.seconds);
    before += plan.violations_before.size();
    after += plan.violations_after.size();
    for (const SoftConstraintViolation& v : plan.violations_after) after_constrained += v.untouched ? 0 : 1;
    converged += plan.converged ? 1 : 0;
    const std::string folder = "edits/" + std::to_string(task.task.index) + "-" + task.task.shape_id;
    fs::create_directories(state.work_dir / folder);
    write_text(state.work_dir / folder / "edit_plan.json", nlohmann::json(plan).dump(1) + "\n");
    if (deformer) {
      const int shape = shape_index(ids, task.task.shape_id);
      const Shape& model_shape = state.collection.shapes[static_cast<std::size_t>(shape)];
      StageContext deform_context = make_context(state, progress);
      deform_context.progress = nullptr;
      auto& session = sessions[shape];
      if (!session) {
        const auto t = Clock::now();
        session = call_stage(deform_plugin, deform_spec->plugin, [&] {
          return deformer->prepare(model_shape, segmentation.shapes[static_cast<std::size_t>(shape)],
                                   segmentation.segment_names, co_constrained[static_cast<std::size_t>(shape)],
                                   deform_context);
        });
        if (!session) throw PluginError(deform_plugin, deform_spec->plugin, "prepare returned no session");
        precompute_seconds += seconds_since(t);
      }
      DeformRequest request;
      try {
        request = deform_request(model, shape, co_constrained[static_cast<std::size_t>(shape)], handle_motions(plan));
      } catch (const InputError& e) {
        rethrow_at(InputError("tasks[" + std::to_string(task.task.index) + "]: " + e.message()), task);
      }
      DeformResult result =
          call_stage(deform_plugin, deform_spec->plugin, [&] { return session->deform(request, deform_context); });
      if (result.V.rows() != model_shape.mesh.V.rows() || !result.V.allFinite()) {
        throw PluginError(deform_plugin, deform_spec->plugin,
                          "returned " + std::to_string(result.V.rows()) + " vertices (finite: " +
                              (result.V.allFinite() ? "yes" : "no") + ") for a mesh of " +
                              std::to_string(model_shape.mesh.V.rows()));
      }
      Mesh deformed = model_shape.mesh;
      deformed.V = to_original(result.V, model_shape.frame);
      write_mesh((state.work_dir / folder / ("deformed." + p.output.format)).string(), deformed);
      nlohmann::json figures = result;
      figures.erase("V");
      worst_gap = std::max(worst_gap, add_contact_gap_figures(model_shape.mesh, segmentation.shapes[static_cast<std::size_t>(shape)].face_segment,
                                                              segmentation.segment_names, result.V, figures));
      write_text(state.work_dir / folder / "deform.json", figures.dump(1) + "\n");
      deform_seconds.push_back(result.solve_seconds);
      worst_residual = std::max(worst_residual, result.handle_residual);
      worst_volume_change = std::max(worst_volume_change, result.volume_change);
      distortion_sum += result.salient_distortion;
      inverted += result.inverted_tets;
    }
    progress.advance();
  }
  progress.finish();
  record_stage(state, *spec, start);
  if (deformer) {
    state.metrics["deform.edits"] = deform_seconds.size();
    state.metrics["deform.seconds_median"] = median(deform_seconds);
    state.metrics["deform.precompute_seconds"] = precompute_seconds;
    state.metrics["deform.handle_residual"] = worst_residual;
    state.metrics["deform.volume_change"] = worst_volume_change;
    state.metrics["deform.salient_distortion"] = deform_seconds.empty() ? 0.0 : distortion_sum / deform_seconds.size();
    state.metrics["deform.inverted_tets"] = inverted;
    state.metrics["deform.contact_gap_change"] = worst_gap;
  }
  state.products.push_back("edits/");
  state.metrics["propagate.tasks"] = p.tasks.size();
  state.metrics["propagate.converged"] = converged;
  state.metrics["propagate.seconds_median"] = median(seconds);
  state.metrics["propagate.violations_before"] = before;
  state.metrics["propagate.violations_after"] = after;
  state.metrics["propagate.violations_after_constrained"] = after_constrained;
}

void run_stages(RunState& state) {
  const Pipeline& p = state.pipeline;
  Collection& collection = state.collection;
  const std::size_t n = collection.shapes.size();

  // segment
  const StageSpec* seg_spec = p.stage(StageKind::Segment);
  std::string plugin_name;
  auto start = Clock::now();
  auto segmenter = create_stage<Segmenter>(state, *seg_spec, &plugin_name);
  Segmentation segmentation;
  {
    Progress progress("segment", n, state.quiet);
    StageContext context = make_context(state, progress);
    segmentation = call_stage(plugin_name, seg_spec->plugin, [&] { return segmenter->segment(collection, context); });
  }
  check_segmentation(segmentation, collection, plugin_name);
  record_stage(state, *seg_spec, start);
  segmentation_metrics(collection, segmentation, state.metrics);
  write_text(state.work_dir / "segmentation.json", nlohmann::json(segmentation).dump(1) + "\n");
  state.products.push_back("segmentation.json");
  if (p.output.segments) {
    write_segments(collection, segmentation, state.work_dir / "segments", p.output.format, state.threads, state.quiet);
    state.products.push_back("segments/");
  }

  // abstract: one shape at a time, in parallel
  const StageSpec* abs_spec = p.stage(StageKind::Abstract);
  if (abs_spec == nullptr) return;
  start = Clock::now();
  auto abstractor = create_stage<Abstractor>(state, *abs_spec, &plugin_name);
  std::vector<Abstraction> abstractions(n);
  {
    Progress progress("abstract", n, state.quiet);
    StageContext context;
    context.threads = 1;  // the host already runs shapes in parallel
    context.seed = p.seed;
    parallel_for(n, state.threads, [&](std::size_t i) {
      abstractions[i] = call_stage(plugin_name, abs_spec->plugin, [&] {
        return abstractor->abstract(collection.shapes[i], segmentation.shapes[i], segmentation.segment_names, context);
      });
      check_abstraction(abstractions[i], collection.shapes[i], segmentation.segment_names.size(), plugin_name);
      progress.advance();
    });
  }
  record_stage(state, *abs_spec, start);
  std::size_t segments = 0, surfaces = 0;
  double coverage = 0, min_coverage = 1;
  for (const Abstraction& a : abstractions) {
    for (const auto& s : a.segments) {
      ++segments;
      surfaces += s.surfaces.size();
      coverage += s.coverage;
      min_coverage = std::min(min_coverage, s.coverage);
    }
  }
  state.metrics["abstract.segments"] = segments;
  state.metrics["abstract.surfaces"] = surfaces;
  state.metrics["abstract.coverage.mean"] = segments == 0 ? 0.0 : coverage / static_cast<double>(segments);
  state.metrics["abstract.coverage.min"] = segments == 0 ? 0.0 : min_coverage;
  write_abstractions(state, abstractions, "abstractions");
  state.products.push_back("abstractions/");

  // cluster: seeds and features (core), then the plugin
  const StageSpec* clu_spec = p.stage(StageKind::Cluster);
  if (clu_spec == nullptr) return;
  start = Clock::now();
  SeedOptions seed_options;
  seed_options.distance_factor = p.seeds.at("distance_factor").get<double>();
  seed_options.samples_per_surface = p.seeds.at("samples_per_surface").get<int>();
  seed_options.curvature_bins = p.seeds.at("curvature_bins").get<int>();
  ClusteringInput input = prepare_clustering(collection, segmentation, abstractions, seed_options, state.threads);
  auto clusterer = create_stage<Clusterer>(state, *clu_spec, &plugin_name);
  Clustering clustering;
  {
    // Clusterers report their own steps (iterations, components), not shapes.
    Progress progress("cluster", input.surfaces.size(), state.quiet, "steps");
    StageContext context = make_context(state, progress);
    clustering = call_stage(plugin_name, clu_spec->plugin, [&] { return clusterer->cluster(input, context); });
  }
  if (clustering.cluster.size() != input.surfaces.size()) {
    throw PluginError(plugin_name, clu_spec->plugin, "returned " + std::to_string(clustering.cluster.size()) +
                                                         " cluster ids for " + std::to_string(input.surfaces.size()) + " surfaces");
  }
  for (int c : clustering.cluster) {
    if (c < 0 || c >= clustering.cluster_count) {
      throw PluginError(plugin_name, clu_spec->plugin, "returned cluster id " + std::to_string(c) + " outside [0, " +
                                                           std::to_string(clustering.cluster_count) + ")");
    }
  }
  clustering.surfaces = input.surfaces;
  const double cluster_seconds = seconds_since(start);
  record_stage(state, *clu_spec, start);
  state.metrics["cluster.seeds"] = input.seed_count;
  state.metrics["cluster.clusters"] = clustering.cluster_count;
  state.metrics["cluster.surfaces"] = input.surfaces.size();
  state.metrics["cluster.seconds"] = cluster_seconds;
  if (collection.truth) {
    // The plain figure against the generator's surface ids is kept next to the fair one.
    const std::vector<int> ids = surface_truth_ids(collection, abstractions, input.surfaces);
    std::vector<int> plain_predicted, plain_truth;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (ids[k] < 0) continue;
      plain_predicted.push_back(clustering.cluster[k]);
      plain_truth.push_back(ids[k]);
    }
    state.metrics["cluster.accuracy_surface_ids"] = clustering_accuracy(plain_predicted, plain_truth);
    state.metrics["cluster.ari_surface_ids"] = adjusted_rand_index(plain_predicted, plain_truth);
    const std::vector<int> truth = surface_truth_classes(collection, abstractions, input.surfaces);
    std::vector<int> predicted_known, truth_known;
    for (std::size_t k = 0; k < truth.size(); ++k) {
      if (truth[k] < 0) continue;
      predicted_known.push_back(clustering.cluster[k]);
      truth_known.push_back(truth[k]);
    }
    state.metrics["cluster.accuracy"] = clustering_accuracy(predicted_known, truth_known);
    state.metrics["cluster.ari"] = adjusted_rand_index(predicted_known, truth_known);
    state.metrics["cluster.truth_coverage"] =
        truth.empty() ? 0.0 : static_cast<double>(truth_known.size()) / static_cast<double>(truth.size());
  }
  write_text(state.work_dir / "clustering.json", nlohmann::json(clustering).dump(1) + "\n");
  state.products.push_back("clustering.json");

  // learn (core)
  start = Clock::now();
  LearnOptions learn_options = learn_options_from_json(p.learn);
  LearnResult learned = learn_handle_model(collection, segmentation, abstractions, clustering, learn_options, state.threads);
  state.stage_results.push_back({{"stage", "learn"}, {"plugin", "core"}, {"seconds", seconds_since(start)}});
  state.metrics["learn.handles"] = learned.model.handles.size();
  state.metrics["learn.conditionals"] = learned.model.conditionals.size();
  state.metrics["learn.significant"] = learned.model.significant.size();
  state.metrics["learn.identities"] = learned.model.identities.size();
  const std::vector<std::string> families = family_names();
  if (collection.truth && !collection.truth->couplings.empty() &&
      std::find(families.begin(), families.end(), collection.truth->family) != families.end()) {
    const CouplingRecall recall = coupling_recall(collection, abstractions, learned.model, CouplingRecallOptions{});
    state.metrics["learn.coupling_recall"] = recall.recall;
    state.metrics["learn.couplings_recalled"] = recall.recalled;
    state.metrics["learn.coupling_top"] = recall.top;
    // Where each documented coupling landed in the ranking (-1: not among the statistics).
    for (std::size_t i = 0; i < recall.rank.size(); ++i) {
      const Coupling& c = collection.truth->couplings[i];
      state.metrics["learn.coupling_rank." + c.dependent + "<-" + c.source] = recall.rank[i];
    }
  }
  write_text(state.work_dir / "handles.json", nlohmann::json(learned.model).dump(1) + "\n");
  state.products.push_back("handles.json");
  write_abstractions(state, learned.co_constrained, "co-constrained");
  state.products.push_back("co-constrained/");

  run_tasks(state, learned.model, segmentation, learned.co_constrained);
}

}  // namespace

RunSummary run_pipeline(const Pipeline& pipeline, PluginHost& host, const RunOptions& options) {
  const int threads = resolve_threads(options.threads);
  const fs::path final_dir = fs::absolute(options.out_dir.empty() ? pipeline.output.dir : options.out_dir).lexically_normal();
  check_output_folder(final_dir);
  fs::create_directories(final_dir.parent_path());
  remove_stale_work_dirs(final_dir);
  const fs::path work_dir =
      final_dir.parent_path() / ("." + final_dir.filename().string() + ".tmp-" + std::to_string(getpid()));
  fs::remove_all(work_dir);
  fs::create_directories(work_dir);

  try {
    auto run_start = Clock::now();
    nlohmann::json metrics = nlohmann::json::object();
    nlohmann::json stage_results = nlohmann::json::array();

    auto t0 = Clock::now();
    Collection collection = load_collection(pipeline.collection, threads, options.quiet);
    std::size_t vertices = 0, faces = 0;
    for (const Shape& s : collection.shapes) {
      vertices += static_cast<std::size_t>(s.mesh.V.rows());
      faces += static_cast<std::size_t>(s.mesh.F.rows());
    }
    metrics["collection.shapes"] = collection.shapes.size();
    metrics["collection.vertices"] = vertices;
    metrics["collection.faces"] = faces;
    stage_results.push_back({{"stage", "collection"},
                             {"plugin", pipeline.collection.generate.empty() ? "folder" : "generate"},
                             {"seconds", seconds_since(t0)}});

    check_task_shapes(pipeline, collection);
    RunState state{pipeline, host, collection, threads, options.quiet, metrics, stage_results, work_dir, {}};
    run_stages(state);
    std::vector<std::string>& products = state.products;

    nlohmann::json results = {{"cohandle_version", version()},
                              {"pipeline", pipeline.name},
                              {"pipeline_file", fs::absolute(pipeline.file).lexically_normal().string()},
                              {"seed", pipeline.seed},
                              {"threads", threads},
                              {"stages", stage_results},
                              {"seconds", seconds_since(run_start)},
                              {"metrics", metrics},
                              {"products", products}};
    write_text(work_dir / "resolved.yaml", to_yaml(pipeline));
    write_text(work_dir / "results.json", results.dump(2) + "\n");

    // Only a complete run reaches its final name.
    if (fs::exists(final_dir)) fs::remove_all(final_dir);
    fs::rename(work_dir, final_dir);
    return {final_dir.string(), results};
  } catch (...) {
    std::error_code ec;
    fs::remove_all(work_dir, ec);
    throw;
  }
}

}  // namespace cohandle
