// components-creases: segments models that come without labels (YK14 §4.1): separate parts,
// cut along concave crease edges, small bits merged; names transferred across the collection
// so that corresponding segments share a name; mirrored segments become symmetric pairs.
#include <string>

#include "cohandle/plugin/manifest.h"
#include "cohandle/segment/compatible_segmentation.h"

namespace {

// The YAML keys are the fields of the library's options; this maps one onto the other.
cohandle::CompatibleSegmentationOptions options_from(const nlohmann::json& params) {
  cohandle::CompatibleSegmentationOptions o;
  o.regions.crease_angle_deg = params.value("crease_angle_deg", o.regions.crease_angle_deg);
  o.regions.crease_edges = params.value("crease_edges", o.regions.crease_edges);
  o.regions.min_segment_area = params.value("min_segment_area", o.regions.min_segment_area);
  o.regions.weld_tolerance = params.value("weld_tolerance", o.regions.weld_tolerance);
  o.symmetry.tolerance = params.value("symmetry_tolerance", o.symmetry.tolerance);
  o.symmetry.pca_axes = params.value("symmetry_pca_axes", o.symmetry.pca_axes);
  o.symmetry.samples = params.value("symmetry_samples", o.symmetry.samples);
  o.transfer.threshold = params.value("transfer_threshold", o.transfer.threshold);
  return o;
}

class ComponentsCreases : public cohandle::Segmenter {
 public:
  explicit ComponentsCreases(const nlohmann::json& params) : options_(options_from(params)) {
    std::string why;
    if (!options_.is_valid(&why)) throw std::invalid_argument(why);
  }

  cohandle::Segmentation segment(const cohandle::Collection& collection,
                                 const cohandle::StageContext& context) override {
    return cohandle::compatible_segmentation(collection, options_, context.threads, context.progress);
  }

 private:
  cohandle::CompatibleSegmentationOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("components-creases", "1.0.0",
                "Segments unlabelled models into parts with compatible names across the collection") {
  const cohandle::CompatibleSegmentationOptions d;
  cohandle::ParamSchema schema;
  schema.add_double("crease_angle_deg", d.regions.crease_angle_deg,
                    "edges whose dihedral angle (between face normals) exceeds this cut a part", 1.0, 180.0, "deg");
  schema.add_enum("crease_edges", d.regions.crease_edges, {"concave", "all", "none"},
                  "which crease edges cut: concave ones (where fused parts meet), all, or none");
  schema.add_double("min_segment_area", d.regions.min_segment_area,
                    "smaller regions merge into their largest neighbour or the nearest part", 0.0, 0.999,
                    "fraction of model area");
  schema.add_double("weld_tolerance", d.regions.weld_tolerance,
                    "vertices closer than this are one vertex (split-vertex OBJ files)", 0.0, 0.1,
                    "fraction of bbox diagonal");
  schema.add_double("symmetry_tolerance", d.symmetry.tolerance,
                    "largest mean distance of the mirrored surface to the surface for a symmetry plane "
                    "or a mirrored segment pair", 1e-6, 0.5, "fraction of bbox diagonal");
  schema.add_bool("symmetry_pca_axes", d.symmetry.pca_axes,
                  "also test planes orthogonal to the principal axes (models that are not axis-aligned)");
  schema.add_int("symmetry_samples", d.symmetry.samples, "surface samples per model for the symmetry test", 16,
                 1000000, "count");
  schema.add_double("transfer_threshold", d.transfer.threshold,
                    "largest descriptor distance between a segment and the group whose name it takes; "
                    "farther segments get a new name", 1e-6, 10.0);
  registrar.add<ComponentsCreases>("components-creases",
                                   "parts from connected components and concave crease cuts, names transferred "
                                   "across the collection, mirrored parts as symmetric pairs",
                                   schema);
}
