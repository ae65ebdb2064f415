#include <algorithm>
#include <filesystem>
#include <map>

#include "cohandle/core/parallel.h"
#include "cohandle/core/progress.h"
#include "cohandle/generate/generator.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/pipeline/run_pipeline.h"

namespace fs = std::filesystem;

namespace cohandle {

namespace {

Collection load_folder(const CollectionSpec& spec, int threads, bool quiet) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(spec.path, ec)) {
    if (entry.is_regular_file() && mesh_format_from_path(entry.path().string())) files.push_back(entry.path());
  }
  if (ec) throw InputError("cannot list the collection folder: " + ec.message(), {spec.path});
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    throw InputError("no mesh files (.obj, .off, .ply, .stl, .gltf, .glb) in the collection folder", {spec.path});
  }
  std::map<std::string, fs::path> by_id;
  for (const fs::path& f : files) {
    auto [it, inserted] = by_id.emplace(f.stem().string(), f);
    if (!inserted) {
      throw InputError("two files give the shape id '" + f.stem().string() + "': " + it->second.filename().string() +
                           " and " + f.filename().string() + "; keep one of them",
                       {spec.path});
    }
  }

  Collection collection;
  collection.category = fs::path(spec.path).filename().string();
  collection.shapes.resize(files.size());
  Progress progress("load", files.size(), quiet);
  parallel_for(files.size(), threads, [&](std::size_t i) {
    const fs::path& file = files[i];
    Shape& shape = collection.shapes[i];
    shape.id = file.stem().string();
    shape.source = file.string();
    shape.mesh = read_mesh(file.string());
    fs::path labels_file = file;
    labels_file.replace_extension(".labels");
    const bool has_label_file = fs::is_regular_file(labels_file);
    if (spec.labels == "label-files" || (spec.labels == "auto" && has_label_file)) {
      if (!has_label_file) {
        throw InputError("no label file " + labels_file.filename().string() +
                             " beside this model (collection.labels is label-files)",
                         {file.string()});
      }
      shape.mesh.labels = read_labels(labels_file.string(), static_cast<std::size_t>(shape.mesh.F.rows()));
    } else if (spec.labels == "none") {
      shape.mesh.labels.clear();
    }
    try {
      shape.frame = normalize(shape.mesh);
    } catch (const InputError& e) {
      throw InputError(e.message(), {file.string()});
    }
    progress.advance();
  });
  progress.finish();
  return collection;
}

}  // namespace

Collection load_collection(const CollectionSpec& spec, int threads, bool quiet) {
  if (spec.generate.empty()) return load_folder(spec, threads, quiet);
  GenerateOptions options;
  options.family = spec.generate;
  options.count = spec.count;
  options.seed = spec.seed;
  options.density = spec.density;
  options.distributions = spec.parameters;
  options.threads = threads;
  Progress progress("generate", static_cast<std::size_t>(spec.count), quiet);
  Collection c = generate_collection(options);
  progress.update(c.shapes.size(), c.shapes.size());
  progress.finish();
  return c;
}

}  // namespace cohandle
