// primitive-fit: every segment abstracted by the box, cylinder or sphere that fits its surface
// best while covering a share of it (YK14 §4.1 "segment abstraction", coverage 90 %). A box
// gives 6 planar surfaces, a cylinder 2 planar caps and a radial surface, a sphere one radial
// surface; each is named "<segment>:<tag>", the tag being the dominant axis of its outward
// normal ("+x", "-z", ...) or "radial". With split_components, each substantial connected piece
// of a segment gets its own primitive ("<segment>#2:<tag>", ... after the largest).
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"
#include "cohandle/geometry/dominant_axis_tags.h"
#include "cohandle/geometry/face_set_moments.h"
#include "cohandle/geometry/fit_primitives.h"
#include "cohandle/geometry/pca.h"
#include "cohandle/geometry/primitive_mesh.h"
#include "cohandle/geometry/sample_surface.h"
#include "cohandle/geometry/segment_pieces.h"
#include "cohandle/core/fnv1a.h"
#include "cohandle/plugin/manifest.h"

namespace {

struct PrimitiveFitOptions {
  double coverage = 0.9;           ///< share of a segment's samples its primitive covers, [0.5, 1] (YK14 §4.1)
  int samples = 2000;              ///< points sampled per segment for the fit, [100, 100000]
  int cylinder_segments = 32;      ///< vertices around a cylinder's rim, [8, 256]
  int sphere_subdivisions = 2;     ///< icosphere subdivisions (20 * 4^n triangles), [0, 5]
  std::vector<std::string> primitives = {"box", "cylinder", "sphere"};  ///< kinds to try, non-empty subset
  double tolerance = 0.01;         ///< covered distance outside, fraction of the segment's diagonal, [0, 0.1]
  int surface_samples = 128;       ///< points sampled on each abstraction surface, [16, 4096]
  bool split_components = false;   ///< one primitive per substantial connected piece of a segment
  double min_component_share = 0.1;  ///< area share a piece needs for a primitive of its own, [0.01, 0.5]

  bool is_valid(std::string* why) const {
    auto fail = [why](const std::string& message) {
      if (why != nullptr) *why = message;
      return false;
    };
    if (!(coverage >= 0.5 && coverage <= 1.0)) return fail("coverage is " + cohandle::format_number(coverage) + ", must be in [0.5, 1]");
    if (samples < 100 || samples > 100000) return fail("samples is " + cohandle::format_number(samples) + ", must be in [100, 100000]");
    if (cylinder_segments < 8 || cylinder_segments > 256) {
      return fail("cylinder_segments is " + cohandle::format_number(cylinder_segments) + ", must be in [8, 256]");
    }
    if (sphere_subdivisions < 0 || sphere_subdivisions > 5) {
      return fail("sphere_subdivisions is " + cohandle::format_number(sphere_subdivisions) + ", must be in [0, 5]");
    }
    if (primitives.empty()) return fail("primitives is empty; list at least one of box, cylinder, sphere");
    std::set<std::string> seen;
    for (const std::string& p : primitives) {
      if (!cohandle::primitive_kind_from_string(p)) {
        return fail("primitives has '" + p + "'; the known primitives are box, cylinder, sphere");
      }
      if (!seen.insert(p).second) return fail("primitives lists '" + p + "' twice");
    }
    if (!(tolerance >= 0.0 && tolerance <= 0.1)) return fail("tolerance is " + cohandle::format_number(tolerance) + ", must be in [0, 0.1]");
    if (surface_samples < 16 || surface_samples > 4096) {
      return fail("surface_samples is " + cohandle::format_number(surface_samples) + ", must be in [16, 4096]");
    }
    if (!(min_component_share >= 0.01 && min_component_share <= 0.5)) {
      return fail("min_component_share is " + cohandle::format_number(min_component_share) + ", must be in [0.01, 0.5]");
    }
    return true;
  }
};

std::string segment_label(const cohandle::Shape& shape, const std::string& segment) {
  return "shape '" + shape.id + "', segment '" + segment + "'";
}

class PrimitiveFit : public cohandle::SegmentAbstractor {
 public:
  explicit PrimitiveFit(const nlohmann::json& params) {
    options_.coverage = params.value("coverage", options_.coverage);
    options_.samples = params.value("samples", options_.samples);
    options_.cylinder_segments = params.value("cylinder_segments", options_.cylinder_segments);
    options_.sphere_subdivisions = params.value("sphere_subdivisions", options_.sphere_subdivisions);
    options_.primitives = params.value("primitives", options_.primitives);
    options_.tolerance = params.value("tolerance", options_.tolerance);
    options_.surface_samples = params.value("surface_samples", options_.surface_samples);
    options_.split_components = params.value("split_components", options_.split_components);
    options_.min_component_share = params.value("min_component_share", options_.min_component_share);
    std::string why;
    // The host has checked types and ranges against the schema; what is left (the names in
    // `primitives`) fails construction, which the host reports as a PluginError.
    if (!options_.is_valid(&why)) throw std::invalid_argument("primitive-fit: " + why);
    fit_options_.coverage = options_.coverage;
    fit_options_.tolerance = options_.tolerance;
    fit_options_.kinds.clear();
    for (const std::string& p : options_.primitives) fit_options_.kinds.push_back(*cohandle::primitive_kind_from_string(p));
  }

 private:
  cohandle::SegmentAbstraction abstract_segment(const cohandle::Shape& shape, int segment, const std::string& name,
                                                const std::vector<int>& faces,
                                                const cohandle::StageContext& context) const override {
    const cohandle::Mesh& mesh = shape.mesh;
    const std::string what = segment_label(shape, name);
    // Zero area relative to the segment's own size, so that tiny but sound parts still pass.
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (int f : faces) {
      for (int k = 0; k < 3; ++k) {
        lo = lo.cwiseMin(mesh.V.row(mesh.F(f, k)).transpose());
        hi = hi.cwiseMax(mesh.V.row(mesh.F(f, k)).transpose());
      }
    }
    const double diagonal = (hi - lo).norm();
    const double area = cohandle::faces_area(mesh.V, mesh.F, faces);
    if (!(diagonal > 0.0) || !(area > 1e-12 * diagonal * diagonal)) {
      throw cohandle::InputError(what + " has no area (its " + std::to_string(faces.size()) +
                                     " faces are degenerate); remove those faces or give them the label of a "
                                     "neighbouring segment",
                                 {shape.source});
    }
    const std::uint64_t seed = cohandle::Fnv1a().add(context.seed).add(shape.id).add(static_cast<std::uint64_t>(segment)).value();
    // One primitive per substantial connected piece when asked; the first (largest) piece keeps
    // the segment's seed and surface names, so a one-piece segment is abstracted as without it.
    std::vector<std::vector<int>> pieces{faces};
    if (options_.split_components) {
      pieces = cohandle::segment_pieces(mesh.V, mesh.F, faces, options_.min_component_share);
      if (pieces.size() == 1) pieces = {faces};
    }
    cohandle::SegmentAbstraction result;
    result.segment = segment;
    double covered = 0.0, weight = 0.0;
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      const std::uint64_t piece_seed =
          k == 0 ? seed : cohandle::Fnv1a().add(seed).add(std::string("piece")).add(static_cast<std::uint64_t>(k)).value();
      const std::string prefix = k == 0 ? name : name + "#" + std::to_string(k + 1);
      const std::string piece_what = pieces.size() == 1 ? what
                                                        : what + " (piece " + std::to_string(k + 1) + " of " +
                                                              std::to_string(pieces.size()) + ")";
      const double coverage = add_piece(shape, segment, prefix, piece_what, pieces[k], piece_seed, result);
      if (pieces.size() == 1) {
        result.coverage = coverage;
      } else {
        // The pieces' coverages weighted by their areas: the share of the segment covered.
        const double piece_area = cohandle::faces_area(mesh.V, mesh.F, pieces[k]);
        covered += piece_area * coverage;
        weight += piece_area;
        result.coverage = covered / weight;
      }
    }
    return result;
  }

  // Fits the primitive of one piece of a segment (its faces `faces`), appends its volume to
  // result.volume and its surfaces, named "<prefix>:<tag>", to result.surfaces; returns the
  // primitive's coverage of the piece's samples.
  double add_piece(const cohandle::Shape& shape, int segment, const std::string& prefix, const std::string& what,
                   const std::vector<int>& faces, std::uint64_t seed, cohandle::SegmentAbstraction& result) const {
    const cohandle::Mesh& mesh = shape.mesh;
    cohandle::SurfaceSamples samples = cohandle::sample_surface(mesh.V, mesh.F, faces, options_.samples, seed);
    cohandle::Pca spread = cohandle::pca(samples.points);
    if (std::sqrt(spread.sigma[1]) <= 1e-6 * std::sqrt(spread.sigma[0])) {
      throw cohandle::InputError(what + " is degenerate: its surface lies on a line or at a point, so no volume "
                                        "can abstract it; remove its sliver faces or merge it into a neighbouring "
                                        "segment",
                                 {shape.source});
    }
    cohandle::PrimitiveChoice choice = cohandle::fit_primitive(samples, fit_options_);
    const cohandle::Primitive& primitive = choice.chosen.primitive;
    cohandle::PrimitiveMesh volume =
        cohandle::primitive_mesh(primitive, options_.cylinder_segments, options_.sphere_subdivisions);

    const int parts = cohandle::primitive_part_count(primitive.kind);
    std::vector<std::string> tags(static_cast<std::size_t>(parts), "radial");
    if (primitive.kind != cohandle::PrimitiveKind::Sphere) {
      const int planar = primitive.kind == cohandle::PrimitiveKind::Box ? 6 : 2;
      std::vector<Eigen::Vector3d> normals;
      for (int p = 0; p < planar; ++p) normals.push_back(cohandle::primitive_part_normal(primitive, p));
      std::vector<std::string> axis_tags = cohandle::dominant_axis_tags(normals);
      for (int p = 0; p < planar; ++p) tags[static_cast<std::size_t>(p)] = axis_tags[static_cast<std::size_t>(p)];
    }

    // The piece's mesh goes after the volume so far: its vertex and face indices shift.
    const Eigen::Index vertex_base = result.volume.V.rows();
    const Eigen::Index face_base = result.volume.F.rows();
    const std::size_t surface_base = result.surfaces.size();
    cohandle::Mesh& all = result.volume;
    all.V.conservativeResize(vertex_base + volume.mesh.V.rows(), Eigen::NoChange);
    all.V.bottomRows(volume.mesh.V.rows()) = volume.mesh.V;
    all.F.conservativeResize(face_base + volume.mesh.F.rows(), Eigen::NoChange);
    all.F.bottomRows(volume.mesh.F.rows()) = volume.mesh.F.array() + static_cast<int>(vertex_base);

    result.surfaces.resize(surface_base + static_cast<std::size_t>(parts));
    for (int f = 0; f < volume.mesh.F.rows(); ++f) {
      result.surfaces[surface_base + static_cast<std::size_t>(volume.face_part[static_cast<std::size_t>(f)])].faces.push_back(
          static_cast<int>(face_base) + f);
    }
    for (int p = 0; p < parts; ++p) {
      cohandle::Surface& surface = result.surfaces[surface_base + static_cast<std::size_t>(p)];
      surface.name = prefix + ":" + tags[static_cast<std::size_t>(p)];
      surface.segment = segment;
      surface.primitive = cohandle::to_string(primitive.kind);
      describe_family(primitive, p, surface);
      fill_geometry(all, cohandle::Fnv1a().add(seed).add(static_cast<std::uint64_t>(p)).value(), surface);
    }
    for (int f : faces) {
      Eigen::Vector3d centroid = (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))).transpose() / 3.0;
      result.surfaces[surface_base + static_cast<std::size_t>(cohandle::nearest_primitive_part(primitive, centroid))]
          .support_faces.push_back(f);
    }
    return choice.chosen.coverage;
  }

  // Family and parameters in the layout documented in surface.h.
  static void describe_family(const cohandle::Primitive& primitive, int part, cohandle::Surface& surface) {
    auto plane = [&](const Eigen::Vector3d& point) {
      Eigen::Vector3d n = cohandle::primitive_part_normal(primitive, part);
      surface.family = cohandle::SurfaceFamily::Plane;
      surface.parameters = {n.x(), n.y(), n.z(), n.dot(point)};
    };
    switch (primitive.kind) {
      case cohandle::PrimitiveKind::Box: {
        const cohandle::OrientedBox& b = primitive.box;
        plane(b.center + cohandle::primitive_part_normal(primitive, part) * b.half_extents[part / 2]);
        break;
      }
      case cohandle::PrimitiveKind::Cylinder: {
        const cohandle::Cylinder& c = primitive.cylinder;
        if (part < 2) {
          plane(c.center + cohandle::primitive_part_normal(primitive, part) * (0.5 * c.length));
        } else {
          surface.family = cohandle::SurfaceFamily::Cylinder;
          surface.parameters = {c.center.x(), c.center.y(), c.center.z(), c.axis.x(), c.axis.y(), c.axis.z(),
                                c.radius, c.length};
        }
        break;
      }
      case cohandle::PrimitiveKind::Sphere: {
        const cohandle::Sphere& s = primitive.sphere;
        surface.family = cohandle::SurfaceFamily::Sphere;
        surface.parameters = {s.center.x(), s.center.y(), s.center.z(), s.radius};
        break;
      }
    }
  }

  void fill_geometry(const cohandle::Mesh& volume, std::uint64_t seed, cohandle::Surface& surface) const {
    const cohandle::FaceSetMoments m = cohandle::face_set_moments(volume.V, volume.F, surface.faces);
    surface.area = m.area;
    surface.normal = m.area_normal / m.area;
    surface.centroid = m.area_centroid / m.area;
    surface.samples = cohandle::sample_surface(volume.V, volume.F, surface.faces, options_.surface_samples, seed).points;
    surface.pca_frame = cohandle::pca(surface.samples).axes;
  }

  PrimitiveFitOptions options_;
  cohandle::FitPrimitiveOptions fit_options_;
};

}  // namespace

COHANDLE_PLUGIN("primitive-fit", "1.0.0", "Segment abstraction by fitted boxes, cylinders and spheres") {
  PrimitiveFitOptions defaults;
  cohandle::ParamSchema schema;
  schema.add_double("coverage", defaults.coverage,
                    "share of a segment's surface samples its primitive must cover (inside or within tolerance)",
                    0.5, 1.0, "fraction");
  schema.add_int("samples", defaults.samples, "points sampled uniformly on each segment for the fit", 100, 100000);
  schema.add_int("cylinder_segments", defaults.cylinder_segments, "vertices around each rim of a cylinder volume", 8,
                 256);
  schema.add_int("sphere_subdivisions", defaults.sphere_subdivisions,
                 "subdivisions of the icosahedron of a sphere volume (20 * 4^n triangles)", 0, 5);
  schema.add_list("primitives", cohandle::ParamType::String, defaults.primitives,
                  "primitives to try: box, cylinder, sphere; the box wins ties");
  schema.add_double("tolerance", defaults.tolerance,
                    "how far outside its primitive a sample still counts as covered", 0.0, 0.1,
                    "fraction of the segment's bbox diagonal");
  schema.add_int("surface_samples", defaults.surface_samples, "points sampled on each abstraction surface", 16,
                 4096);
  schema.add_bool("split_components", defaults.split_components,
                  "one primitive per connected piece of a segment with at least min_component_share of its area "
                  "(smaller pieces join the nearest); surfaces of the second largest are named <segment>#2:<tag>, ...");
  schema.add_double("min_component_share", defaults.min_component_share,
                    "area share a connected piece needs for a primitive of its own (with split_components)", 0.01, 0.5,
                    "fraction of the segment's area");
  registrar.add<PrimitiveFit>("primitive-fit",
                              "each segment becomes the box, cylinder or sphere that fits it best while covering "
                              "`coverage` of it; box faces and cylinder caps are planes, the rest radial",
                              schema);
}
