// given-labels: segments are the part labels the models came with (OBJ groups, glTF node
// names or .labels files), with names shared across the collection.
#include <algorithm>
#include <map>
#include <set>
#include <string>

#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"

namespace {

struct GivenLabelsOptions {
  std::string missing = "error";  ///< shape without labels: "error" or "single-segment"
  std::string single_segment_name = "whole";  ///< segment name used by "single-segment"
};

// "wheel-front-left" <-> "wheel-front-right": the name with every whole token "left" swapped
// for "right" and back; empty when the name has neither.
std::string mirrored_name(const std::string& name) {
  std::string out;
  bool changed = false;
  std::size_t i = 0;
  auto is_sep = [](char c) { return c == '-' || c == '_' || c == '.' || c == ' '; };
  while (i < name.size()) {
    std::size_t j = i;
    while (j < name.size() && !is_sep(name[j])) ++j;
    std::string token = name.substr(i, j - i);
    if (token == "left") { token = "right"; changed = true; }
    else if (token == "right") { token = "left"; changed = true; }
    else if (token == "Left") { token = "Right"; changed = true; }
    else if (token == "Right") { token = "Left"; changed = true; }
    out += token;
    if (j < name.size()) out += name[j];
    i = j + 1;
  }
  return changed ? out : std::string();
}

class GivenLabels : public cohandle::Segmenter {
 public:
  explicit GivenLabels(const nlohmann::json& params) {
    options_.missing = params.value("missing", options_.missing);
    options_.single_segment_name = params.value("single_segment_name", options_.single_segment_name);
  }

  cohandle::Segmentation segment(const cohandle::Collection& collection,
                                 const cohandle::StageContext& context) override {
    std::set<std::string> names;
    for (const cohandle::Shape& shape : collection.shapes) {
      const std::size_t faces = static_cast<std::size_t>(shape.mesh.F.rows());
      if (shape.mesh.labels.empty()) {
        if (options_.missing == "error") {
          throw cohandle::InputError(
              "shape '" + shape.id + "' has no part labels; give it OBJ groups, glTF node names or a "
              "'.labels' file, or set stages.segment.params.missing: single-segment",
              {shape.source});
        }
        names.insert(options_.single_segment_name);
      } else if (shape.mesh.labels.size() != faces) {
        throw cohandle::InputError("shape '" + shape.id + "' has " + std::to_string(shape.mesh.labels.size()) +
                                       " labels for " + std::to_string(faces) + " faces",
                                   {shape.source});
      } else {
        names.insert(shape.mesh.labels.begin(), shape.mesh.labels.end());
      }
    }
    cohandle::Segmentation result;
    result.segment_names.assign(names.begin(), names.end());
    std::map<std::string, int> index;
    for (std::size_t i = 0; i < result.segment_names.size(); ++i) index[result.segment_names[i]] = static_cast<int>(i);

    result.shapes.resize(collection.shapes.size());
    for (std::size_t s = 0; s < collection.shapes.size(); ++s) {
      const cohandle::Shape& shape = collection.shapes[s];
      cohandle::ShapeSegmentation& out = result.shapes[s];
      out.shape_id = shape.id;
      const std::size_t faces = static_cast<std::size_t>(shape.mesh.F.rows());
      out.face_segment.resize(faces);
      for (std::size_t f = 0; f < faces; ++f) {
        out.face_segment[f] = shape.mesh.labels.empty() ? index.at(options_.single_segment_name)
                                                        : index.at(shape.mesh.labels[f]);
      }
      if (context.progress) context.progress(s + 1, collection.shapes.size());
    }
    for (std::size_t i = 0; i < result.segment_names.size(); ++i) {
      std::string mirror = mirrored_name(result.segment_names[i]);
      auto it = index.find(mirror);
      if (!mirror.empty() && it != index.end() && static_cast<int>(i) < it->second) {
        result.symmetric_pairs.emplace_back(static_cast<int>(i), it->second);
      }
    }
    return result;
  }

 private:
  GivenLabelsOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("given-labels", "1.0.0", "Segments from the part labels the models came with") {
  GivenLabelsOptions defaults;
  cohandle::ParamSchema schema;
  schema.add_enum("missing", defaults.missing, {"error", "single-segment"},
                  "what to do with a shape that has no labels: fail, or make it one segment");
  schema.add_string("single_segment_name", defaults.single_segment_name,
                    "segment name given to unlabelled shapes when missing is single-segment");
  registrar.add<GivenLabels>("given-labels",
                             "per-face segments from OBJ groups, glTF node names or .labels files; "
                             "left/right name pairs become symmetric pairs",
                             schema);
}
