#include "cohandle/pipeline/run_pipeline.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <cerrno>
#include <csignal>
#include <unistd.h>

#include "cohandle/core/parallel.h"
#include "cohandle/core/progress.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/segmenter.h"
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

    std::optional<Segmentation> segmentation;
    for (const StageSpec& spec : pipeline.stages) {
      const PluginInfo* plugin = host.find_plugin(spec.kind, spec.plugin);
      const std::string plugin_name = plugin ? plugin->name : spec.plugin;
      auto start = Clock::now();
      if (spec.kind != StageKind::Segment) {
        throw InputError("stage '" + to_string(spec.kind) + "' cannot run in this version of cohandle, which runs "
                         "only the segment stage");
      }
      std::shared_ptr<Stage> stage = host.create(spec.kind, spec.plugin, spec.params);
      auto segmenter = std::dynamic_pointer_cast<Segmenter>(stage);
      if (!segmenter) throw PluginError(plugin_name, spec.plugin, "the created object is not a Segmenter");
      Progress progress("segment", collection.shapes.size(), options.quiet);
      StageContext context;
      context.threads = threads;
      context.seed = pipeline.seed;
      context.progress = [&progress](std::size_t done, std::size_t total) { progress.update(done, total); };
      Segmentation result = call_stage(plugin_name, spec.plugin, [&] { return segmenter->segment(collection, context); });
      progress.finish();
      check_segmentation(result, collection, plugin_name);
      segmentation = std::move(result);
      stage_results.push_back({{"stage", to_string(spec.kind)}, {"plugin", spec.plugin}, {"seconds", seconds_since(start)}});
    }

    std::vector<std::string> products;
    if (segmentation) {
      segmentation_metrics(collection, *segmentation, metrics);
      write_text(work_dir / "segmentation.json", nlohmann::json(*segmentation).dump(1) + "\n");
      products.push_back("segmentation.json");
      if (pipeline.output.segments) {
        write_segments(collection, *segmentation, work_dir / "segments", pipeline.output.format, threads, options.quiet);
        products.push_back("segments/");
      }
    }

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
