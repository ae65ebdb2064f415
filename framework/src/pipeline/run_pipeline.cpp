#include "cohandle/pipeline/run_pipeline.h"
#include "cohandle/pipeline/shards.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include <cerrno>
#include <csignal>
#include <unistd.h>

#include <Eigen/Geometry>

#include "cohandle/cache/sha256.h"
#include "cohandle/cache/stage_cache.h"
#include "cohandle/cache/stage_key.h"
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
#include "cohandle/deform/symmetry_figures.h"
#include "cohandle/deform/deform_request.h"
#include "cohandle/deform/moved_abstraction.h"
#include "cohandle/propagate/handle_configuration.h"
#include "cohandle/propagate/handle_motions.h"
#include "cohandle/stages/deformer.h"
#include "cohandle/propagate/plan_task.h"
#include "cohandle/propagate/propagation_options.h"
#include "cohandle/pipeline/semantic_parameters.h"
#include "cohandle/propagate/style_transfer.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/segment/replace_component.h"
#include "cohandle/version.h"
#include "stage_step.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

using namespace stage_step;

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
  if (!state.write_outputs) return;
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

// ---- the stages ----

StageKey segment_key(RunState& state) {
  const Pipeline& p = state.pipeline;
  const Collection& collection = state.collection;
  const StageSpec& spec = *p.stage(StageKind::Segment);
  nlohmann::json c = plugin_components(state, spec);
  c["seed"] = p.seed;
  c["category"] = collection.category;
  if (collection.truth) c["truth_sha256"] = sha256_hex(canonical_json(nlohmann::json(*collection.truth)));
  nlohmann::json shapes = nlohmann::json::array();
  for (std::size_t i = 0; i < collection.shapes.size(); ++i) {
    shapes.push_back(input_ref(shape_item(collection.shapes[i].id), state.shape_keys[i]));
  }
  c["inputs"] = {{"shapes", shapes}};
  return record_key(state, "segment", std::move(c));
}

// The segmentation of `key`, loaded from the cache or computed (and stored).
StepOutcome<Segmentation> segment_outcome(RunState& state, const StageKey& key) {
  const Collection& collection = state.collection;
  const StageSpec& spec = *state.pipeline.stage(StageKind::Segment);
  return get_or_compute<Segmentation>(state, "segment", key, [&](nlohmann::json&) {
    std::string plugin_name;
    auto segmenter = create_stage<Segmenter>(state, spec, &plugin_name);
    Progress progress("segment", collection.shapes.size(), state.quiet);
    StageContext context = make_context(state, progress);
    Segmentation s =
        plugin_call<Segmentation>(state, spec, plugin_name, [&] { return segmenter->segment(collection, context); });
    check_segmentation(s, collection, plugin_name);
    return s;
  });
}

Segmentation run_segment(RunState& state, StageKey* key_out) {
  const Pipeline& p = state.pipeline;
  const Collection& collection = state.collection;
  const StageSpec& spec = *p.stage(StageKind::Segment);
  const StageKey key = segment_key(state);
  *key_out = key;
  StageRecord record("segment", spec.plugin);
  auto outcome = segment_outcome(state, key);
  record_step(state, record, key, outcome);
  const Segmentation& segmentation = outcome.value;
  segmentation_metrics(collection, segmentation, state.metrics);
  if (state.write_outputs) write_text(state.work_dir / "segmentation.json", nlohmann::json(segmentation).dump(1) + "\n");
  state.products.push_back("segmentation.json");
  if (p.output.segments && state.write_outputs) {
    write_segments(collection, segmentation, state.work_dir / "segments", p.output.format, state.threads, state.quiet);
    state.products.push_back("segments/");
  }
  return outcome.value;
}

// What an abstractor reads of the segmentation for one shape: its per-face segments and the names.
std::string shape_segmentation_sha256(const Segmentation& s, std::size_t shape) {
  Sha256 h;
  const std::vector<int>& faces = s.shapes[shape].face_segment;
  h.add(static_cast<std::uint64_t>(faces.size()));
  h.add(faces.data(), faces.size() * sizeof(int));
  h.add(static_cast<std::uint64_t>(s.segment_names.size()));
  for (const std::string& name : s.segment_names) h.add(name);
  return h.hex();
}

// The abstract key of every shape, in collection order.
std::vector<StageKey> abstract_keys(RunState& state, const Segmentation& segmentation) {
  const Pipeline& p = state.pipeline;
  const Collection& collection = state.collection;
  const StageSpec& spec = *p.stage(StageKind::Abstract);
  const std::size_t n = collection.shapes.size();
  const nlohmann::json identity = plugin_components(state, spec);
  std::vector<StageKey> shape_keys;
  for (std::size_t i = 0; i < n; ++i) {
    nlohmann::json c = identity;
    c["seed"] = p.seed;
    c["shape"] = collection.shapes[i].id;
    c["inputs"] = {{"shape", input_ref(shape_item(collection.shapes[i].id), state.shape_keys[i])},
                   {"segmentation", input_ref("segment", shape_segmentation_sha256(segmentation, i))}};
    const std::string item = "abstract[" + collection.shapes[i].id + "]";
    shape_keys.push_back(record_key(state, item, std::move(c)));
  }
  return shape_keys;
}

// The abstractions of the shapes `which` (indices into the collection), loaded or computed in
// parallel; outcomes[k] belongs to which[k].
std::vector<StepOutcome<Abstraction>> abstract_shapes(RunState& state, const Segmentation& segmentation,
                                                      const std::vector<StageKey>& shape_keys,
                                                      const std::vector<std::size_t>& which) {
  const Collection& collection = state.collection;
  const StageSpec& spec = *state.pipeline.stage(StageKind::Abstract);
  // The plugin is loaded only when a shape is not in the cache.
  std::once_flag created;
  std::shared_ptr<Abstractor> abstractor;
  std::string plugin_name = spec.plugin;
  std::vector<StepOutcome<Abstraction>> outcomes(which.size());
  Progress progress("abstract", which.size(), state.quiet);
  StageContext context;
  context.threads = 1;  // the host already runs shapes in parallel
  context.seed = state.pipeline.seed;
  // Isolated calls fork, which only the main thread may do: then one shape at a time.
  parallel_for(which.size(), state.isolate ? 1 : state.threads, [&](std::size_t k) {
    const std::size_t i = which[k];
    outcomes[k] = get_or_compute<Abstraction>(state, "abstract", shape_keys[i], [&](nlohmann::json&) {
      std::call_once(created, [&] { abstractor = create_stage<Abstractor>(state, spec, &plugin_name); });
      Abstraction a = plugin_call<Abstraction>(state, spec, plugin_name, [&] {
        return abstractor->abstract(collection.shapes[i], segmentation.shapes[i], segmentation.segment_names, context);
      });
      check_abstraction(a, collection.shapes[i], segmentation.segment_names.size(), plugin_name);
      return a;
    });
    progress.advance();
  });
  progress.finish();
  return outcomes;
}

// abstract: one shape at a time, in parallel; each shape is its own cache entry.
std::vector<Abstraction> run_abstract(RunState& state, const Segmentation& segmentation, std::vector<std::string>* keys) {
  const Collection& collection = state.collection;
  const StageSpec& spec = *state.pipeline.stage(StageKind::Abstract);
  const std::size_t n = collection.shapes.size();
  StageRecord record("abstract", spec.plugin);
  const std::vector<StageKey> shape_keys = abstract_keys(state, segmentation);
  for (std::size_t i = 0; i < n; ++i) {
    record.keys[collection.shapes[i].id] = shape_keys[i].key;
    keys->push_back(shape_keys[i].key);
  }
  std::vector<std::size_t> all(n);
  for (std::size_t i = 0; i < n; ++i) all[i] = i;
  std::vector<StepOutcome<Abstraction>> outcomes = abstract_shapes(state, segmentation, shape_keys, all);
  std::vector<Abstraction> abstractions(n);
  for (std::size_t i = 0; i < n; ++i) abstractions[i] = std::move(outcomes[i].value);
  record.items = n;
  for (const auto& o : outcomes) {
    record.loaded += o.cached ? 1 : 0;
    record.loaded_seconds += o.cached ? o.computed_seconds : 0.0;
  }
  record_stage(state, record);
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
  return abstractions;
}

// cluster: seeds and features (core), then the plugin; one entry for both.
Clustering run_cluster(RunState& state, const Segmentation& segmentation, const std::string& segment_key,
                       const std::vector<Abstraction>& abstractions, const std::vector<std::string>& abstract_keys,
                       StageKey* key_out) {
  const Pipeline& p = state.pipeline;
  const Collection& collection = state.collection;
  const StageSpec& spec = *p.stage(StageKind::Cluster);
  nlohmann::json c = plugin_components(state, spec);
  c["core"] = core_components(state);
  c["seed"] = p.seed;
  c["seeds"] = p.seeds;
  nlohmann::json inputs = nlohmann::json::array();
  for (std::size_t i = 0; i < collection.shapes.size(); ++i) {
    inputs.push_back(input_ref("abstract[" + collection.shapes[i].id + "]", abstract_keys[i]));
  }
  c["inputs"] = {{"segment", input_ref("segment", segment_key)}, {"abstract", inputs}};
  const StageKey key = record_key(state, "cluster", std::move(c));
  *key_out = key;

  StageRecord record("cluster", spec.plugin);
  auto outcome = get_or_compute<Clustering>(state, "cluster", key, [&](nlohmann::json& info) {
    SeedOptions seed_options;
    seed_options.distance_factor = p.seeds.at("distance_factor").get<double>();
    seed_options.samples_per_surface = p.seeds.at("samples_per_surface").get<int>();
    seed_options.curvature_bins = p.seeds.at("curvature_bins").get<int>();
    seed_options.partners = seed_partners_from_string(p.seeds.at("partners").get<std::string>());
    seed_options.partner_count = p.seeds.at("partner_count").get<int>();
    seed_options.all_partners_up_to = p.seeds.at("all_partners_up_to").get<int>();
    ClusteringInput input = prepare_clustering(collection, segmentation, abstractions, seed_options, state.threads);
    std::string plugin_name;
    auto clusterer = create_stage<Clusterer>(state, spec, &plugin_name);
    Clustering clustering;
    {
      // Clusterers report their own steps (iterations, components), not shapes.
      Progress progress("cluster", input.surfaces.size(), state.quiet, "steps");
      StageContext context = make_context(state, progress);
      clustering = plugin_call<Clustering>(state, spec, plugin_name, [&] { return clusterer->cluster(input, context); });
    }
    if (clustering.cluster.size() != input.surfaces.size()) {
      throw PluginError(plugin_name, spec.plugin, "returned " + std::to_string(clustering.cluster.size()) +
                                                      " cluster ids for " + std::to_string(input.surfaces.size()) + " surfaces");
    }
    for (int id : clustering.cluster) {
      if (id < 0 || id >= clustering.cluster_count) {
        throw PluginError(plugin_name, spec.plugin, "returned cluster id " + std::to_string(id) + " outside [0, " +
                                                        std::to_string(clustering.cluster_count) + ")");
      }
    }
    clustering.surfaces = input.surfaces;
    info["seed_count"] = input.seed_count;
    return clustering;
  });
  record_step(state, record, key, outcome);
  const Clustering& clustering = outcome.value;
  state.metrics["cluster.seeds"] = outcome.info.at("seed_count");
  state.metrics["cluster.clusters"] = clustering.cluster_count;
  state.metrics["cluster.surfaces"] = clustering.surfaces.size();
  // The time of the computation, also when loaded, so that ablations compare clusterers' times.
  state.metrics["cluster.seconds"] = outcome.computed_seconds;
  if (collection.truth) {
    // The plain figure against the generator's surface ids is kept next to the fair one.
    const std::vector<int> ids = surface_truth_ids(collection, abstractions, clustering.surfaces);
    std::vector<int> plain_predicted, plain_truth;
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (ids[k] < 0) continue;
      plain_predicted.push_back(clustering.cluster[k]);
      plain_truth.push_back(ids[k]);
    }
    state.metrics["cluster.accuracy_surface_ids"] = clustering_accuracy(plain_predicted, plain_truth);
    state.metrics["cluster.ari_surface_ids"] = adjusted_rand_index(plain_predicted, plain_truth);
    const std::vector<int> truth = surface_truth_classes(collection, abstractions, clustering.surfaces);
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
  if (state.write_outputs) write_text(state.work_dir / "clustering.json", nlohmann::json(clustering).dump(1) + "\n");
  state.products.push_back("clustering.json");
  return outcome.value;
}

// The handle model in one payload and each shape's co-constrained abstraction in one of its
// own, so that loading decodes the shapes in parallel (decoding, not reading, is what takes time).
Codec<LearnResult> learn_codec(int threads) {
  auto shape_payload = [](std::size_t i) { return "co_constrained-" + std::to_string(i) + ".cbor"; };
  return {[=](const LearnResult& r) {
            Payloads p{{"model.cbor", to_cbor_bytes({{"model", r.model}, {"notes", r.notes},
                                                     {"shapes", r.co_constrained.size()}})}};
            for (std::size_t i = 0; i < r.co_constrained.size(); ++i) {
              p.emplace(shape_payload(i), to_cbor_bytes(nlohmann::json(r.co_constrained[i])));
            }
            return p;
          },
          [=](const Payloads& p) {
            const nlohmann::json j = from_cbor_bytes(p.at("model.cbor"));
            LearnResult r;
            r.model = j.at("model").get<HandleModel>();
            r.notes = j.at("notes").get<std::vector<std::string>>();
            r.co_constrained.resize(j.at("shapes").get<std::size_t>());
            parallel_for(r.co_constrained.size(), threads, [&](std::size_t i) {
              r.co_constrained[i] = from_cbor_bytes(p.at(shape_payload(i))).get<Abstraction>();
            });
            return r;
          }};
}

// learn (core): the handle model and the co-constrained abstractions.
LearnResult run_learn(RunState& state, const Segmentation& segmentation, const std::vector<Abstraction>& abstractions,
                      const Clustering& clustering, const StageKey& cluster_key, StageKey* key_out) {
  const Pipeline& p = state.pipeline;
  const Collection& collection = state.collection;
  nlohmann::json c = {{"stage", "learn"},
                      {"plugin", "core"},
                      {"core", core_components(state)},
                      {"options", p.learn},
                      {"inputs", {{"cluster", input_ref("cluster", cluster_key.key)}}}};
  const StageKey key = record_key(state, "learn", std::move(c));
  *key_out = key;
  StageRecord record("learn", "core");
  auto outcome = get_or_compute<LearnResult>(
      state, "learn", key,
      [&](nlohmann::json&) {
        const LearnOptions learn_options = learn_options_from_json(p.learn);
        return learn_handle_model(collection, segmentation, abstractions, clustering, learn_options, state.threads);
      },
      learn_codec(state.threads));
  record_step(state, record, key, outcome);
  const LearnResult& learned = outcome.value;
  // The fallbacks the learn step took (one model, degenerate surfaces, ...) are the user's to know.
  for (const std::string& note : learned.notes) {
    if (!state.quiet) std::fprintf(stderr, "note: learn: %s\n", note.c_str());
    state.notes.push_back("learn: " + note);
  }
  state.metrics["learn.handles"] = learned.model.handles.size();
  state.metrics["learn.conditionals"] = learned.model.conditionals.size();
  state.metrics["learn.significant"] = learned.model.significant.size();
  state.metrics["learn.identities"] = learned.model.identities.size();
  const std::vector<std::string> families = family_names();
  if (collection.truth && !collection.truth->couplings.empty() &&
      std::find(families.begin(), families.end(), collection.truth->family) != families.end()) {
    CouplingRecallOptions recall_options;
    recall_options.in_plane_deg = std::min(learn_options_from_json(p.learn).rotation_std_deg, 89.0);
    // The handles' truth surfaces and their agreement with them, found once for both counts.
    const auto surfaces =
        handle_truth_surfaces(collection, abstractions, learned.model, recall_options.min_instance_share);
    const HandleTruthAgreement agreement = handle_truth_agreement(collection, abstractions, learned.model);
    const FamilyInfo& family = family_info(collection.truth->family);
    const CouplingRecall recall =
        coupling_recall(learned.model, surfaces, collection.truth->couplings, family.witnesses, recall_options);
    state.metrics["learn.coupling_recall"] = recall.recall;
    state.metrics["learn.couplings_recalled"] = recall.recalled;
    state.metrics["learn.coupling_top"] = recall.top;
    // The same, crediting a handle's DOF only where it follows the truth surface's own.
    CouplingRecallOptions confirmed_options = recall_options;
    confirmed_options.min_witness_agreement = 0.9;
    state.metrics["learn.couplings_recalled_confirmed"] =
        coupling_recall(learned.model, surfaces, collection.truth->couplings, family.witnesses, confirmed_options,
                        &agreement)
            .recalled;
    // What exact measurements of the generator's parameters would give on this sample.
    if (collection.truth->models.size() >= 3) {
      state.metrics["learn.coupling_recall_parameters"] =
          parameter_forest_recall(*collection.truth, CouplingRecallOptions{}).recall;
    }
    // Where each documented coupling landed in the ranking (-1: not among the statistics).
    for (std::size_t i = 0; i < recall.rank.size(); ++i) {
      const Coupling& coupling = collection.truth->couplings[i];
      const std::string name = coupling.dependent + "<-" + coupling.source;
      state.metrics["learn.coupling_rank." + name] = recall.rank[i];
      // The rank of the statistic that recalls it (one statistic recalls one coupling), or -1.
      const auto& ranked = learned.model.significant;
      const auto at = std::find(ranked.begin(), ranked.end(), recall.recalled_by[i]);
      state.metrics["learn.coupling_recalled_at." + name] =
          recall.recalled_by[i] >= 0 && at != ranked.end() ? static_cast<int>(at - ranked.begin()) : -1;
    }
  }
  if (state.write_outputs) write_text(state.work_dir / "handles.json", nlohmann::json(learned.model).dump(1) + "\n");
  state.products.push_back("handles.json");
  write_abstractions(state, learned.co_constrained, "co-constrained");
  state.products.push_back("co-constrained/");
  return outcome.value;
}

// A solver's answer as JSON, to cross the boundary of an isolated call.
nlohmann::json solution_json(const PropagationSolution& s) {
  return {{"values", s.values},       {"status", s.status},         {"objective_before", s.objective_before},
          {"objective_after", s.objective_after}, {"iterations", s.iterations}, {"seconds", s.seconds},
          {"message", s.message}};
}

PropagationSolution solution_from_json(const nlohmann::json& j) {
  PropagationSolution s;
  s.values = j.at("values").get<std::vector<double>>();
  s.status = j.at("status").get<std::string>();
  s.objective_before = j.at("objective_before").get<double>();
  s.objective_after = j.at("objective_after").get<double>();
  s.iterations = j.at("iterations").get<int>();
  s.seconds = j.at("seconds").get<double>();
  s.message = j.at("message").get<std::string>();
  return s;
}

// deform: each plan applied to its model's original mesh (docs/deformation.md). Each edit is a
// cache entry keyed by its plan's key and the model's shape key; the deformer is prepared once
// per edited model, when the first of its edits that is not in the cache needs it.
class DeformStep {
 public:
  DeformStep(RunState& state, const StageSpec& spec, const HandleModel& model, const Segmentation& segmentation,
             const std::vector<Abstraction>& co_constrained, const StageKey& learn_key)
      : state_(state),
        spec_(spec),
        model_(model),
        segmentation_(segmentation),
        co_constrained_(co_constrained),
        learn_key_(learn_key),
        identity_(plugin_components(state, spec)),
        record_("deform", spec.plugin) {
    record_.seconds = 0.0;  // the time of apply() calls, which interleave with the propagation
    identity_["core"] = core_components(state);
    identity_["seed"] = state.pipeline.seed;
    plugin_name_ = spec.plugin;
  }

  // Deforms the task's model by `plan` and writes deformed.<format> and deform.json into `folder`.
  // `name` is the plan's item name ("<task>-<shape>").
  void apply(const TaskSpec& task, int shape, const EditPlan& plan, const StageKey& plan_key, const std::string& name,
             const std::string& folder) {
    const auto start = Clock::now();
    const Shape& model_shape = state_.collection.shapes[static_cast<std::size_t>(shape)];
    nlohmann::json c = identity_;
    c["inputs"] = {{"plan", input_ref("propagate[" + name + "]", plan_key.key)},
                   {"shape", input_ref(shape_item(model_shape.id), state_.shape_keys[static_cast<std::size_t>(shape)])},
                   {"learn", input_ref("learn", learn_key_.key)}};
    const StageKey key = record_key(state_, "deform[" + name + "]", std::move(c));
    record_.keys[name] = key.key;
    const std::size_t index = static_cast<std::size_t>(shape);
    DeformRequest request;
    try {
      request = deform_request(model_, shape, co_constrained_[index], handle_motions(plan));
    } catch (const InputError& e) {
      rethrow_at(InputError("tasks[" + std::to_string(task.task.index) + "]: " + e.message()), task);
    }
    auto outcome = get_or_compute<DeformResult>(state_, "deform", key, [&](nlohmann::json& info) {
      return deform(shape, model_shape, request, info);
    });
    const DeformResult& result = outcome.value;
    ++record_.items;
    if (outcome.cached) {
      ++record_.loaded;
      record_.loaded_seconds += outcome.computed_seconds;
    }
    ++(outcome.cached ? state_.edits_loaded : state_.edits_computed);
    if (!state_.write_outputs) {
      record_.seconds += seconds_since(start);
      return;
    }
    // The preparation is counted where it was done, also when its edit is loaded.
    precompute_seconds_ += outcome.info.value("prepare_seconds", 0.0);
    Mesh deformed = model_shape.mesh;
    deformed.V = to_original(result.V, model_shape.frame);
    write_mesh((state_.work_dir / folder / ("deformed." + state_.pipeline.output.format)).string(), deformed);
    // The edited model also as glTF binary, for viewers, with its parts as nodes.
    if (state_.pipeline.output.format != "glb") write_mesh((state_.work_dir / folder / "deformed.glb").string(), deformed);
    // Beside the answer, what it answers: the model before the edit and the handles (the
    // co-constrained volumes) where the edit puts them; co-constrained/ has them before it.
    Mesh original = model_shape.mesh;
    original.V = to_original(model_shape.mesh.V, model_shape.frame);
    write_mesh((state_.work_dir / folder / ("original." + state_.pipeline.output.format)).string(), original);
    write_mesh((state_.work_dir / folder / ("handles." + state_.pipeline.output.format)).string(),
               abstraction_mesh(moved_abstraction(co_constrained_[index], request), model_shape));
    nlohmann::json figures = result;
    figures.erase("V");
    worst_gap_ = std::max(worst_gap_, add_contact_gap_figures(model_shape.mesh, segmentation_.shapes[index].face_segment,
                                                            segmentation_.segment_names, result.V, figures));
    worst_symmetry_ = std::max(worst_symmetry_, add_symmetry_figures(model_shape.mesh, segmentation_.shapes[index].face_segment,
                                                                   segmentation_.symmetric_pairs, result.V, figures));
    write_text(state_.work_dir / folder / "deform.json", figures.dump(1) + "\n");
    deform_seconds_.push_back(result.solve_seconds);
    worst_residual_ = std::max(worst_residual_, result.handle_residual);
    worst_volume_change_ = std::max(worst_volume_change_, result.volume_change);
    distortion_sum_ += result.salient_distortion;
    inverted_ += result.inverted_tets;
    record_.seconds += seconds_since(start);
  }

  /// Seconds spent in apply() so far.
  double seconds() const { return record_.seconds; }

  void finish() {
    record_stage(state_, record_);
    nlohmann::json& m = state_.metrics;
    m["deform.edits"] = deform_seconds_.size();
    m["deform.seconds_median"] = median(deform_seconds_);
    m["deform.precompute_seconds"] = precompute_seconds_;
    m["deform.handle_residual"] = worst_residual_;
    m["deform.volume_change"] = worst_volume_change_;
    m["deform.salient_distortion"] = deform_seconds_.empty() ? 0.0 : distortion_sum_ / deform_seconds_.size();
    m["deform.inverted_tets"] = inverted_;
    m["deform.contact_gap_change"] = worst_gap_;
    m["deform.symmetry_change"] = worst_symmetry_;
  }

 private:
  DeformResult deform(int shape, const Shape& model_shape, const DeformRequest& request, nlohmann::json& info) {
    if (!deformer_) deformer_ = create_stage<Deformer>(state_, spec_, &plugin_name_);
    StageContext context;
    context.threads = state_.threads;
    context.seed = state_.pipeline.seed;
    const auto index = static_cast<std::size_t>(shape);
    if (state_.isolate) {
      // An isolated call cannot keep a session between calls: the child prepares and deforms.
      const nlohmann::json answer = plugin_call<nlohmann::json>(state_, spec_, plugin_name_, [&]() -> nlohmann::json {
        const auto t = Clock::now();
        std::unique_ptr<DeformSession> fresh = deformer_->prepare(model_shape, segmentation_.shapes[index],
                                                                  segmentation_.segment_names, co_constrained_[index], context);
        if (!fresh) throw PluginError(plugin_name_, spec_.plugin, "prepare returned no session");
        const double prepared = seconds_since(t);
        return {{"result", fresh->deform(request, context)}, {"prepare_seconds", prepared}};
      });
      info["prepare_seconds"] = answer.at("prepare_seconds").get<double>();
      DeformResult result = answer.at("result").get<DeformResult>();
      check_result(result, model_shape);
      return result;
    }
    auto& session = sessions_[shape];
    double prepare_seconds = 0.0;
    if (!session) {
      const auto t = Clock::now();
      // A session stays in this process: the time limit applies, isolation cannot.
      run_with_time_limit(plugin_name_, spec_.plugin, fault_policy(state_, spec_), [&] {
        session = deformer_->prepare(model_shape, segmentation_.shapes[index], segmentation_.segment_names,
                                     co_constrained_[index], context);
      });
      if (!session) throw PluginError(plugin_name_, spec_.plugin, "prepare returned no session");
      prepare_seconds = seconds_since(t);
    }
    info["prepare_seconds"] = prepare_seconds;
    DeformResult result =
        plugin_call<DeformResult>(state_, spec_, plugin_name_, [&] { return session->deform(request, context); });
    check_result(result, model_shape);
    return result;
  }

  void check_result(const DeformResult& result, const Shape& model_shape) const {
    if (result.V.rows() != model_shape.mesh.V.rows() || !result.V.allFinite()) {
      throw PluginError(plugin_name_, spec_.plugin,
                        "returned " + std::to_string(result.V.rows()) + " vertices (finite: " +
                            (result.V.allFinite() ? "yes" : "no") + ") for a mesh of " +
                            std::to_string(model_shape.mesh.V.rows()));
    }
  }

  RunState& state_;
  const StageSpec& spec_;
  const HandleModel& model_;
  const Segmentation& segmentation_;
  const std::vector<Abstraction>& co_constrained_;
  const StageKey& learn_key_;
  nlohmann::json identity_;
  StageRecord record_;
  std::string plugin_name_;
  std::shared_ptr<Deformer> deformer_;
  std::map<int, std::unique_ptr<DeformSession>> sessions_;  // one per edited model, prepared once
  std::vector<double> deform_seconds_;
  double precompute_seconds_ = 0.0, worst_residual_ = 0.0, worst_volume_change_ = 0.0, distortion_sum_ = 0.0,
         worst_gap_ = 0.0, worst_symmetry_ = 0.0;
  long long inverted_ = 0;
};

// The target collection of a style-transfer task: the handle model of a previous run.
HandleModel read_style_target(const TaskSpec& task, std::string* sha256) {
  const fs::path file = fs::path(task.style_target_run) / "handles.json";
  const std::string where = "tasks[" + std::to_string(task.task.index) + "] (style-transfer on '" + task.task.shape_id + "')";
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    throw InputError(where + ": no handles.json in the target run " + task.style_target_run +
                         " (a relative path is read from the working directory); run the target collection's pipeline "
                         "with a cluster stage first",
                     task.where);
  }
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  *sha256 = sha256_hex(text);
  try {
    return nlohmann::json::parse(text).get<HandleModel>();
  } catch (const std::exception& e) {
    throw InputError(where + ": " + file.string() + " is not a handle model (" + e.what() + ")", task.where);
  }
}

// reconstruct (HS19 §3): the task's component replaced by the most similar one of the collection;
// writes the new model, the model before, and reconstruct.json into the task's folder.
nlohmann::json run_reconstruct(RunState& state, const TaskSpec& task, const Segmentation& segmentation,
                               const std::vector<std::string>& ids) {
  const std::string where = "tasks[" + std::to_string(task.task.index) + "] (reconstruct on '" + task.task.shape_id + "')";
  const auto& names = segmentation.segment_names;
  const auto it = std::find(names.begin(), names.end(), task.reconstruct_segment);
  if (it == names.end()) {
    rethrow_at(InputError(where + ": unknown segment '" + task.reconstruct_segment + "'" +
                          did_you_mean(task.reconstruct_segment, names) + "; segments: " + [&] {
                            std::string list;
                            for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
                            return list;
                          }()),
               task);
  }
  const int shape = shape_index(ids, task.task.shape_id);
  ComponentReplacement r;
  try {
    r = replace_component(state.collection, segmentation, shape, static_cast<int>(it - names.begin()));
  } catch (const InputError& e) {
    rethrow_at(InputError(where + ": " + e.message()), task);
  }
  const Shape& model_shape = state.collection.shapes[static_cast<std::size_t>(shape)];
  const std::string folder = "edits/" + std::to_string(task.task.index) + "-" + task.task.shape_id;
  fs::create_directories(state.work_dir / folder);
  Mesh rebuilt = r.model;
  rebuilt.V = to_original(r.model.V, model_shape.frame);
  const std::string& format = state.pipeline.output.format;
  write_mesh((state.work_dir / folder / ("reconstructed." + format)).string(), rebuilt);
  if (format != "glb") write_mesh((state.work_dir / folder / "reconstructed.glb").string(), rebuilt);
  Mesh original = model_shape.mesh;
  original.V = to_original(model_shape.mesh.V, model_shape.frame);
  write_mesh((state.work_dir / folder / ("original." + format)).string(), original);
  nlohmann::json candidates = nlohmann::json::array();
  for (const ComponentCandidate& c : r.candidates) candidates.push_back({{"shape", c.shape_id}, {"distance", c.distance}});
  const nlohmann::json summary = {{"shape", r.shape_id},
                                  {"segment", r.segment},
                                  {"donor", r.donor},
                                  {"distance", r.distance},
                                  {"scale", r.scale},
                                  {"translation", {r.translation.x(), r.translation.y(), r.translation.z()}},
                                  {"candidates", candidates},
                                  {"vertices", r.model.V.rows()},
                                  {"faces", r.model.F.rows()}};
  write_text(state.work_dir / folder / "reconstruct.json", summary.dump(1) + "\n");
  return summary;
}

// propagate: every task against the learned model, one edit plan per model it changes
// (docs/propagation.md, docs/applications.md); then, with a deform stage, each plan applied to
// its model. A co-deform task plans its model and then every other model of the collection.
void run_tasks(RunState& state, const LearnResult& learned, const StageKey& learn_key, const Segmentation& segmentation) {
  const Pipeline& p = state.pipeline;
  const StageSpec* spec = p.stage(StageKind::Propagate);
  if (spec == nullptr || p.tasks.empty()) return;
  const HandleModel& model = learned.model;
  std::unique_ptr<DeformStep> deform_step;
  if (const StageSpec* deform_spec = p.stage(StageKind::Deform)) {
    deform_step = std::make_unique<DeformStep>(state, *deform_spec, model, segmentation, learned.co_constrained, learn_key);
  }
  StageRecord record("propagate", spec->plugin);
  const PropagationOptions options = propagation_options_from_json(p.propagation);
  const unsigned long long seed = options.seed < 0 ? p.seed : static_cast<unsigned long long>(options.seed);
  nlohmann::json identity = plugin_components(state, *spec);
  identity["core"] = core_components(state);
  identity["propagation"] = p.propagation;
  identity["seed"] = seed;
  std::string plugin_name = spec->plugin;
  std::shared_ptr<Propagator> propagator;  // loaded when a plan is not in the cache
  std::vector<std::string> ids;
  for (const Shape& s : state.collection.shapes) ids.push_back(s.id);
  std::vector<double> seconds;
  std::size_t before = 0, after = 0, after_constrained = 0, converged = 0, plans = 0;
  std::size_t co_deformed = 0, co_skipped = 0, styled = 0;
  int style_matched_min = -1;
  Progress progress("propagate", p.tasks.size(), state.quiet, "tasks");
  StageContext context = make_context(state, progress);
  context.progress = nullptr;  // a task is one solve per model; the host counts tasks
  std::size_t reconstructed = 0;
  double reconstruct_distance = 0.0;
  for (const TaskSpec& task : p.tasks) {
    if (task.task.kind == TaskKind::Reconstruct && state.owned_models != nullptr) {
      progress.advance();  // not cached: the final run reconstructs
      continue;
    }
    if (task.task.kind == TaskKind::Reconstruct) {
      const nlohmann::json r = run_reconstruct(state, task, segmentation, ids);
      ++reconstructed;
      reconstruct_distance = std::max(reconstruct_distance, r.at("distance").get<double>());
      progress.advance();
      continue;
    }
    nlohmann::json task_components = identity;
    task_components["task"] = task.source;
    task_components["task_index"] = task.task.index;
    task_components["inputs"] = {{"learn", input_ref("learn", learn_key.key)}};
    if (task.task.kind == TaskKind::Semantic) {
      // What the task's names are bound to is part of what it asks.
      nlohmann::json bindings = nlohmann::json::object();
      for (const SemanticParameter& s : p.semantic) {
        if (std::find(task.semantic.begin(), task.semantic.end(), s.name) != task.semantic.end()) {
          bindings[s.name] = s.handle + " " + s.dof;
        }
      }
      task_components["semantic"] = bindings;
    }
    // A style transfer solves against the target collection's statistics on this collection's handles.
    HandleModel styled_model;
    const HandleModel* task_model = &model;
    nlohmann::json style_summary;
    if (task.task.kind == TaskKind::StyleTransfer) {
      std::string target_sha256;
      const HandleModel target = read_style_target(task, &target_sha256);
      StyleCorrespondence correspondence;
      try {
        correspondence = match_style_handles(model, target);
      } catch (const InputError& e) {
        rethrow_at(InputError("tasks[" + std::to_string(task.task.index) + "] (style-transfer on '" + task.task.shape_id +
                              "'): target run " + task.style_target_run + ": " + e.message()),
                   task);
      }
      int standing_of = -1;
      if (task.style_transfer == "standing") {
        for (std::size_t i = 0; i < state.collection.shapes.size(); ++i) {
          if (state.collection.shapes[i].id == task.task.shape_id) standing_of = static_cast<int>(i);
        }
      }
      styled_model = transfer_statistics(model, target, correspondence, standing_of);
      task_model = &styled_model;
      task_components["style_target_sha256"] = target_sha256;
      task_components["style_transfer"] = task.style_transfer;
      style_summary = {{"target_run", task.style_target_run},
                       {"transfer", task.style_transfer},
                       {"target_category", target.category},
                       {"target_handles", target.handles.size()},
                       {"matched_handles", correspondence.matched},
                       {"unmatched_handles", correspondence.unmatched}};
      style_matched_min = style_matched_min < 0 ? correspondence.matched : std::min(style_matched_min, correspondence.matched);
      ++styled;
    }
    // The models the task changes: its own, and for a co-deformation every other one after it.
    std::vector<EditTask> items = {task.task};
    if (task.task.kind == TaskKind::CoDeform) {
      for (const std::string& id : ids) {
        if (id == task.task.shape_id) continue;
        EditTask carried = task.task;
        carried.shape_id = id;
        for (Edit& e : carried.edits) e.shape_id = id;
        items.push_back(carried);
      }
    }
    nlohmann::json co_models = nlohmann::json::array(), co_skips = nlohmann::json::array();
    for (std::size_t item = 0; item < items.size(); ++item) {
      const EditTask& edit_task = items[item];
      const bool carried = item > 0;
      const int item_shape = shape_index(ids, edit_task.shape_id);
      if (state.owned_models != nullptr && !(*state.owned_models)[static_cast<std::size_t>(item_shape)]) continue;
      const std::string name = std::to_string(task.task.index) + "-" + edit_task.shape_id;
      nlohmann::json c = task_components;
      if (carried) c["carried_to"] = edit_task.shape_id;
      const StageKey key = record_key(state, "propagate[" + name + "]", std::move(c));
      std::optional<StepOutcome<EditPlan>> outcome;
      try {
        outcome = get_or_compute<EditPlan>(state, "propagate", key, [&](nlohmann::json&) {
          if (!propagator) propagator = create_stage<Propagator>(state, *spec, &plugin_name);
          try {
            return plan_task(
                *task_model, ids, edit_task, options, seed,
                [&](const PropagationProblem& problem) {
                  return plugin_call<PropagationSolution>(
                      state, *spec, plugin_name, [&] { return propagator->solve(problem, context); }, solution_json,
                      solution_from_json);
                },
                spec->plugin);
          } catch (const PipelineError&) {
            throw;
          } catch (const InputError& e) {
            rethrow_at(e, task);
          }
        });
      } catch (const PipelineError&) {
        throw;
      } catch (const InputError& e) {
        if (!carried) throw;
        // A model the edit cannot be carried to (it lacks the handle, or the value is not
        // admissible there) is skipped, and the skip is reported: in the notes, the task's
        // co_deform.json and the metrics.
        const std::string note = "tasks[" + std::to_string(task.task.index) + "] (co-deform): model '" +
                                 edit_task.shape_id + "' skipped: " + e.message();
        if (!state.quiet) std::fprintf(stderr, "note: %s\n", note.c_str());
        state.notes.push_back(note);
        co_skips.push_back({{"shape", edit_task.shape_id}, {"reason", e.message()}});
        ++co_skipped;
        continue;
      }
      record.keys[name] = key.key;
      ++record.items;
      if (outcome->cached) {
        ++record.loaded;
        record.loaded_seconds += outcome->computed_seconds;
      }
      const EditPlan& plan = outcome->value;
      // The user is told when an edit was overridden or went beyond the collection's range (YK14 §4.4).
      if (!state.quiet) {
        for (const std::string& note : plan.notes) {
          if (note.find("overridden") != std::string::npos || note.find("beyond its range") != std::string::npos) {
            if (carried) {
              std::fprintf(stderr, "note: tasks[%d] (%s): %s\n", task.task.index, edit_task.shape_id.c_str(), note.c_str());
            } else {
              std::fprintf(stderr, "note: tasks[%d]: %s\n", task.task.index, note.c_str());
            }
          }
        }
      }
      ++plans;
      seconds.push_back(plan.seconds);
      before += plan.violations_before.size();
      after += plan.violations_after.size();
      for (const SoftConstraintViolation& v : plan.violations_after) after_constrained += v.untouched ? 0 : 1;
      converged += plan.converged ? 1 : 0;
      const std::string folder = "edits/" + name;
      if (state.write_outputs) {
        fs::create_directories(state.work_dir / folder);
        write_text(state.work_dir / folder / "edit_plan.json", nlohmann::json(plan).dump(1) + "\n");
        if (!style_summary.is_null()) write_text(state.work_dir / folder / "style_transfer.json", style_summary.dump(1) + "\n");
      }
      if (deform_step) {
        deform_step->apply(task, item_shape, plan, key, name, folder);
      } else {
        ++(outcome->cached ? state.edits_loaded : state.edits_computed);
      }
      if (task.task.kind == TaskKind::CoDeform) {
        co_models.push_back(edit_task.shape_id);
        ++co_deformed;
      }
    }
    if (task.task.kind == TaskKind::CoDeform && state.write_outputs) {
      const nlohmann::json summary = {{"source", task.task.shape_id},
                                      {"models", co_models},
                                      {"skipped", co_skips},
                                      {"folders", [&] {
                                         nlohmann::json f = nlohmann::json::array();
                                         for (const auto& m : co_models) {
                                           f.push_back("edits/" + std::to_string(task.task.index) + "-" + m.get<std::string>());
                                         }
                                         return f;
                                       }()}};
      write_text(state.work_dir / "edits" / (std::to_string(task.task.index) + "-" + task.task.shape_id) / "co_deform.json",
                 summary.dump(1) + "\n");
    }
    progress.advance();
  }
  progress.finish();
  if (deform_step) record.seconds = seconds_since(record.start) - deform_step->seconds();
  record_stage(state, record);
  if (deform_step) deform_step->finish();
  state.products.push_back("edits/");
  state.metrics["propagate.tasks"] = p.tasks.size();
  state.metrics["propagate.plans"] = plans;
  state.metrics["propagate.converged"] = converged;
  state.metrics["propagate.seconds_median"] = median(seconds);
  state.metrics["propagate.violations_before"] = before;
  state.metrics["propagate.violations_after"] = after;
  state.metrics["propagate.violations_after_constrained"] = after_constrained;
  if (std::any_of(p.tasks.begin(), p.tasks.end(), [](const TaskSpec& t) { return t.task.kind == TaskKind::CoDeform; })) {
    state.metrics["co_deform.models"] = co_deformed;
    state.metrics["co_deform.skipped"] = co_skipped;
  }
  if (reconstructed > 0) {
    state.metrics["reconstruct.tasks"] = reconstructed;
    state.metrics["reconstruct.distance_max"] = reconstruct_distance;
  }
  if (styled > 0) {
    state.metrics["style_transfer.tasks"] = styled;
    state.metrics["style_transfer.matched_handles_min"] = style_matched_min;
  }
}

void run_stages(RunState& state) {
  const Pipeline& p = state.pipeline;
  StageKey segment_key, cluster_key, learn_key;
  const Segmentation segmentation = run_segment(state, &segment_key);
  if (p.stage(StageKind::Abstract) == nullptr) return;
  std::vector<std::string> abstract_keys;
  const std::vector<Abstraction> abstractions = run_abstract(state, segmentation, &abstract_keys);
  if (p.stage(StageKind::Cluster) == nullptr) return;
  const Clustering clustering = run_cluster(state, segmentation, segment_key.key, abstractions, abstract_keys, &cluster_key);
  const LearnResult learned = run_learn(state, segmentation, abstractions, clustering, cluster_key, &learn_key);
  if (state.analysis) {
    state.analysis->collection = state.collection;
    state.analysis->segmentation = segmentation;
    state.analysis->co_constrained = learned.co_constrained;
    state.analysis->model = learned.model;
  }
  check_semantic_parameters(p.semantic, learned.model);
  if (!state.run_tasks) return;
  std::vector<std::string> ids;
  for (const Shape& s : state.collection.shapes) ids.push_back(s.id);
  for (const TaskSpec& task : p.tasks) check_semantic_task(task, p.semantic, learned.model, shape_index(ids, task.task.shape_id));
  run_tasks(state, learned, learn_key, segmentation);
}

// The shapes of shard `shard`, balanced by faces, in collection order.
std::vector<std::size_t> shard_shapes(const Collection& collection, const ShardSpec& shard) {
  std::vector<std::size_t> faces;
  for (const Shape& s : collection.shapes) faces.push_back(static_cast<std::size_t>(s.mesh.F.rows()));
  const std::vector<int> of = assign_shards(faces, shard.count);
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < of.size(); ++i) {
    if (of[i] == shard.index) mine.push_back(i);
  }
  return mine;
}

// What every shard sets up first: the collection, the cache, a run state and the shapes' keys.
struct ShardRun {
  ShardRun(const Pipeline& pipeline, PluginHost& host, const RunOptions& options, const fs::path& work_dir)
      : threads(resolve_threads(options.threads)),
        collection(load_collection(pipeline.collection, threads, options.quiet)),
        cache(fs::absolute(options.cache_dir).lexically_normal().string()),
        state{pipeline, host, collection, threads, options.quiet, metrics, stage_results,
              work_dir, {},   nullptr,    nlohmann::json::array(),       {},      {}, {}, options.isolate} {
    check_task_shapes(pipeline, collection);
    state.cache = &cache;
    state.shape_keys.resize(collection.shapes.size());
    parallel_for(collection.shapes.size(), threads,
                 [&](std::size_t i) { state.shape_keys[i] = shape_sha256(collection.shapes[i]); });
  }
  int threads;
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json stage_results = nlohmann::json::array();
  Collection collection;
  StageCache cache;
  RunState state;
};

// The Learn and Tasks phases of run_shard: every stage up to learn from the cache (or computed),
// then, for Tasks, the task items of the shard's models; no outputs (a scratch folder, removed).
ShardSummary run_collection_shard(const Pipeline& pipeline, PluginHost& host, const RunOptions& options,
                                  const ShardSpec& shard) {
  const auto start = Clock::now();
  ShardSummary summary;
  summary.shard = shard;
  // Nothing is written there; it is where a stray write would land instead of the working folder.
  const fs::path scratch = fs::temp_directory_path() / ("cohandle-shard-" + std::to_string(getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  on_fatal_cleanup([scratch] {
    std::error_code ec;
    fs::remove_all(scratch, ec);
  });
  struct RemoveScratch {
    fs::path folder;
    ~RemoveScratch() {
      on_fatal_cleanup(nullptr);
      std::error_code ec;
      fs::remove_all(folder, ec);
    }
  } remove_scratch{scratch};
  ShardRun run(pipeline, host, options, scratch);
  RunState& state = run.state;
  const Collection& collection = run.collection;
  state.write_outputs = false;
  state.run_tasks = shard.phase == ShardPhase::Tasks;
  std::vector<char> owned(collection.shapes.size(), 0);
  if (shard.phase == ShardPhase::Tasks) {
    for (std::size_t i : shard_shapes(collection, shard)) {
      owned[i] = 1;
      summary.shape_ids.push_back(collection.shapes[i].id);
    }
  }
  summary.shapes = summary.shape_ids.size();
  state.owned_models = &owned;
  run_stages(state);
  for (const auto& stage : run.stage_results) {
    const bool cached = stage.value("cached", false);
    if (stage.value("stage", "") == "segment") summary.segment_cached = cached;
    if (stage.value("stage", "") == "learn") summary.learn_cached = cached;
  }
  summary.computed = state.edits_computed;
  summary.loaded = state.edits_loaded;
  summary.seconds = seconds_since(start);
  return summary;
}

}  // namespace

ShardSummary run_shard(const Pipeline& pipeline, PluginHost& host, const RunOptions& options, const ShardSpec& shard) {
  if (options.cache_dir.empty()) {
    throw InputError("a shard stores its results in the stage cache, and this run has none: give --cache DIR (a "
                     "folder every shard and the final run share; docs/cluster.md)");
  }
  if (shard.count < 1 || shard.index < 0 || shard.index >= shard.count) {
    throw InputError("shard " + std::to_string(shard.index) + "/" + std::to_string(shard.count) +
                     ": expected 0 <= i < N");
  }
  if (shard.phase == ShardPhase::Learn && shard.count != 1) {
    throw InputError("--phase learn runs the collection-wide stages in one process: give no --shard (it is 0/1)");
  }
  if (shard.phase != ShardPhase::Shapes) {
    if (pipeline.stage(StageKind::Cluster) == nullptr) {
      throw InputError("--phase " + to_string(shard.phase) + ": pipeline '" + pipeline.name +
                       "' has no cluster stage, so there is no collection-wide phase; its shards are --phase shapes");
    }
    return run_collection_shard(pipeline, host, options, shard);
  }
  const auto start = Clock::now();
  ShardSummary summary;
  summary.shard = shard;
  ShardRun run(pipeline, host, options, fs::path());
  RunState& state = run.state;
  const Collection& collection = run.collection;
  StageCache& cache = run.cache;
  const std::vector<std::size_t> mine = shard_shapes(collection, shard);
  summary.shapes = mine.size();
  for (std::size_t i : mine) summary.shape_ids.push_back(collection.shapes[i].id);

  const StageKey seg_key = segment_key(state);
  const StepOutcome<Segmentation> segmentation = segment_outcome(state, seg_key);
  summary.segment_cached = segmentation.cached;
  if (pipeline.stage(StageKind::Abstract) == nullptr) {
    summary.seconds = seconds_since(start);
    return summary;
  }
  const std::vector<StageKey> keys = abstract_keys(state, segmentation.value);
  // The marker: this shard's shapes, by their abstract keys, are all in the cache.
  nlohmann::json c = {{"stage", "shard"}, {"index", shard.index}, {"count", shard.count},
                      {"inputs", {{"segment", input_ref("segment", seg_key.key)}}}};
  nlohmann::json shapes = nlohmann::json::array();
  for (std::size_t i : mine) shapes.push_back(input_ref("abstract[" + collection.shapes[i].id + "]", keys[i].key));
  c["inputs"]["abstract"] = shapes;
  const StageKey marker = make_stage_key(std::move(c));
  if (cache.get("shard", marker.key)) {
    summary.already_complete = true;
    summary.seconds = seconds_since(start);
    return summary;
  }
  const std::vector<StepOutcome<Abstraction>> outcomes = abstract_shapes(state, segmentation.value, keys, mine);
  for (const auto& o : outcomes) (o.cached ? summary.loaded : summary.computed) += 1;
  CacheEntry entry;
  entry.stage = "shard";
  entry.key = marker;
  entry.payloads = {{"shapes.json", nlohmann::json(summary.shape_ids).dump() + "\n"}};
  entry.seconds = seconds_since(start);
  cache.put(std::move(entry));
  summary.seconds = seconds_since(start);
  return summary;
}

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
  // A stage past its time limit ends the process from a watchdog; the run's folder goes with it.
  on_fatal_cleanup([work_dir] {
    std::error_code ec;
    fs::remove_all(work_dir, ec);
  });
  struct ClearCleanup {
    ~ClearCleanup() { on_fatal_cleanup(nullptr); }
  } clear_cleanup;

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
    std::unique_ptr<StageCache> cache;
    if (!options.cache_dir.empty()) cache = std::make_unique<StageCache>(fs::absolute(options.cache_dir).lexically_normal().string());
    RunState state{pipeline, host,    collection, threads, options.quiet, metrics, stage_results,
                   work_dir, {},      nullptr,    nlohmann::json::array(),     {},      {}, {}, options.isolate};
    state.cache = cache.get();
    state.analysis = options.analysis;
    state.shape_keys.resize(collection.shapes.size());
    parallel_for(collection.shapes.size(), threads,
                 [&](std::size_t i) { state.shape_keys[i] = shape_sha256(collection.shapes[i]); });
    for (std::size_t i = 0; i < collection.shapes.size(); ++i) {
      const Shape& s = collection.shapes[i];
      state.keys.push_back({{"item", shape_item(s.id)},
                            {"key", state.shape_keys[i]},
                            {"components", {{"stage", "collection"}, {"shape", s.id}, {"content_sha256", state.shape_keys[i]}}},
                            {"source", s.source}});
    }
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
                              {"notes", state.notes},
                              {"products", products}};
    if (cache) {
      const CacheStats stats = cache->stats();
      results["cache"] = {{"dir", cache->folder()},
                          {"hits", stats.hits},
                          {"misses", stats.misses},
                          {"stored", stats.stored},
                          {"rejected", stats.rejected}};
    } else {
      results["cache"] = nullptr;
    }
    write_text(work_dir / "keys.json",
               nlohmann::json({{"format", "cohandle-keys"}, {"format_version", 1}, {"items", state.keys}}).dump(1) + "\n");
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
