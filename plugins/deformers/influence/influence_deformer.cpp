// influence: He & Sun 2019 §5.2, the closed-form component deformation. Per component the
// user-editing and system-anchored handles split it by a plane through its centroid, and each
// vertex follows the handle of its side scaled by HS19's piecewise influence factor k of its
// distance to the handle (internal constraints); vertices of an untouched component inside the
// box of a moving one follow that one (external constraints); a cylinder handle scaled radially
// moves every vertex of its component by p + D·R (the wheel rule). docs/deformation.md,
// "## influence", says how the paper is read where it is terse.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"
#include "cohandle/stages/deformer.h"
#include "common/handle_vertices.h"

namespace {

using Clock = std::chrono::steady_clock;
using cohandle::deform::HandleIndex;

struct InfluenceOptions {
  double match_distance = 0.01;  ///< a surface moves original vertices within this distance of it (bbox diagonal 1)
  double near = 0.1;             ///< HS19's first threshold (k = 1 below it), in units of the handle's region depth
  double far = 1.0;              ///< HS19's second threshold (k = 1/d above it), same unit; > near
  /// The overlap region of a component: "volume", its abstraction volume (inside or within
  /// overlap_margin of it), or "box", HS19's box: the bounding box of its vertices grown by
  /// overlap_margin.
  std::string overlap = "volume";
  double overlap_margin = 0.01;  ///< bbox diagonal 1
  bool external_constraints = true;  ///< overlap regions of untouched components follow the moving one
};

// Generalised winding number of a closed triangle mesh at p: the sum of the solid angles of its
// triangles (Van Oosterom & Strackee 1983) over 4π; about 1 inside, 0 outside.
double winding_number(const cohandle::Mesh& volume, const Eigen::Vector3d& p) {
  double total = 0.0;
  for (Eigen::Index f = 0; f < volume.F.rows(); ++f) {
    const Eigen::Vector3d a = volume.V.row(volume.F(f, 0)).transpose() - p;
    const Eigen::Vector3d b = volume.V.row(volume.F(f, 1)).transpose() - p;
    const Eigen::Vector3d c = volume.V.row(volume.F(f, 2)).transpose() - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double num = a.dot(b.cross(c));
    const double den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    total += 2.0 * std::atan2(num, den);
  }
  return total / (4.0 * std::acos(-1.0));
}

// A cylinder target whose transform scales the radius (isotropically across the axis, any scale
// along it, any translation): HS19's wheel rule applies.
struct WheelEdit {
  Eigen::Vector3d center, axis, shift;
  double radius_increase = 0.0;  // R
  double axial_scale = 1.0;
};

std::optional<WheelEdit> wheel_edit(const cohandle::Surface& surface, const cohandle::SurfaceTarget& target) {
  if (surface.family != cohandle::SurfaceFamily::Cylinder || surface.parameters.size() < 8) return std::nullopt;
  if (!cohandle::deform::moves(target) || !target.vertex_targets.empty()) return std::nullopt;
  const std::vector<double>& q = surface.parameters;
  WheelEdit w;
  w.center = Eigen::Vector3d(q[0], q[1], q[2]);
  w.axis = Eigen::Vector3d(q[3], q[4], q[5]);
  const double radius = q[6];
  if (!w.center.allFinite() || !w.axis.allFinite() || !(w.axis.norm() > 0.0) || !(radius > 0.0)) return std::nullopt;
  w.axis.normalize();
  const Eigen::Matrix3d A = target.transform.linear();
  const Eigen::Vector3d u1 = w.axis.unitOrthogonal();
  const Eigen::Vector3d u2 = w.axis.cross(u1);
  const double radial = 0.5 * (u1.dot(A * u1) + u2.dot(A * u2));
  w.axial_scale = w.axis.dot(A * w.axis);
  const Eigen::Matrix3d aa = w.axis * w.axis.transpose();
  const Eigen::Matrix3d model = radial * (Eigen::Matrix3d::Identity() - aa) + w.axial_scale * aa;
  if ((A - model).norm() > 1e-9 * std::max(1.0, A.norm())) return std::nullopt;
  if (std::abs(radial - 1.0) <= 1e-12) return std::nullopt;
  w.radius_increase = (radial - 1.0) * radius;
  w.shift = target.transform * w.center - w.center;
  return w;
}

// HS19 §5.2.1's rule for one vertex, extended to the axial scale and the centre's motion.
Eigen::Vector3d wheel_position(const WheelEdit& w, const Eigen::Vector3d& p) {
  const Eigen::Vector3d q = p - w.center;
  const Eigen::Vector3d along = q.dot(w.axis) * w.axis;
  const Eigen::Vector3d across = q - along;
  const double r = across.norm();
  const Eigen::Vector3d D = r > 1e-12 ? Eigen::Vector3d(across / r) : Eigen::Vector3d::Zero();
  return p + w.shift + D * w.radius_increase + (w.axial_scale - 1.0) * along;
}

// One component's deformation for one request: either the wheel rule or handles with regions.
struct ComponentField {
  int segment = -1;
  std::optional<WheelEdit> wheel;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  struct Handle {
    Eigen::Vector3d center;
    int target = -1;  // -1: HS19's system-anchored point mirrored through the centroid
    double depth = 1.0;        // the unit of distance: from the handle to its region's boundary
    double band_factor = 1.0;  // k in [near, far): 1 / (D_min + D_max) over the region's vertices
  };
  std::vector<Handle> handles;
  Eigen::Vector3d split_normal = Eigen::Vector3d::Zero();  // two handles: (h0 - h1) / |h0 - h1|

  int region(const Eigen::Vector3d& p) const {
    if (handles.size() == 1) return 0;
    if (handles.size() == 2) return (p - centroid).dot(split_normal) >= 0.0 ? 0 : 1;
    int best = 0;
    double best_score = -std::numeric_limits<double>::infinity();
    for (std::size_t h = 0; h < handles.size(); ++h) {
      const Eigen::Vector3d dir = handles[h].center - centroid;
      const double len = dir.norm();
      const double score = len > 0.0 ? (p - centroid).dot(dir) / len : -(p - handles[h].center).norm();
      if (score > best_score) {
        best_score = score;
        best = static_cast<int>(h);
      }
    }
    return best;
  }

  // HS19 §5.2.1: k = 1 near the handle, 1 / (D_min + D_max) in the band, 1 / D beyond.
  static double factor(double d, double band_factor, const InfluenceOptions& o) {
    if (d < o.near) return 1.0;
    if (d <= o.far) return band_factor;
    return std::min(1.0, 1.0 / d);  // a handle never moves a vertex farther than itself (far < 1)
  }

  Eigen::Vector3d position(const HandleIndex& index, const cohandle::DeformRequest& request,
                           const InfluenceOptions& o, const Eigen::Vector3d& p) const {
    if (wheel) return wheel_position(*wheel, p);
    const Handle& h = handles[static_cast<std::size_t>(region(p))];
    if (h.target < 0) return p;
    const cohandle::SurfaceTarget& target = request.targets[static_cast<std::size_t>(h.target)];
    if (!cohandle::deform::moves(target)) return p;
    const double k = factor((p - h.center).norm() / h.depth, h.band_factor, o);
    return p + k * (cohandle::deform::target_position(index, target, p) - p);  // p_new = p + temp · k
  }
};

class InfluenceSession : public cohandle::DeformSession {
 public:
  InfluenceSession(HandleIndex index, const InfluenceOptions& options, int threads)
      : index_(std::move(index)), options_(options) {
    const std::size_t ns = index_.segment_vertices.size();
    centroid_.resize(ns, Eigen::Vector3d::Zero());
    box_min_.resize(ns, Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()));
    box_max_.resize(ns, Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity()));
    extent_.resize(ns, 0.0);
    vertex_segments_.resize(static_cast<std::size_t>(index_.mesh.V.rows()));
    for (std::size_t s = 0; s < ns; ++s) {
      for (int v : index_.segment_vertices[s]) {
        const Eigen::Vector3d p = index_.mesh.V.row(v).transpose();
        centroid_[s] += p;
        box_min_[s] = box_min_[s].cwiseMin(p);
        box_max_[s] = box_max_[s].cwiseMax(p);
        vertex_segments_[static_cast<std::size_t>(v)].push_back(static_cast<int>(s));
      }
      if (!index_.segment_vertices[s].empty()) {
        centroid_[s] /= static_cast<double>(index_.segment_vertices[s].size());
        extent_[s] = (box_max_[s] - box_min_[s]).norm();
      }
    }
    // The overlap regions do not depend on the edit: per component, the other components'
    // vertices in it, found once here.
    overlap_.resize(ns);
    const Eigen::Index nv = index_.mesh.V.rows();
    const Eigen::Vector3d margin = Eigen::Vector3d::Constant(options_.overlap_margin);
    for (std::size_t s = 0; s < ns; ++s) {
      const cohandle::Mesh& volume = index_.abstraction.segments[s].volume;
      const bool use_volume = options_.overlap == "volume" && volume.F.rows() > 0;
      Eigen::Vector3d lo = box_min_[s], hi = box_max_[s];
      if (use_volume) {
        lo = volume.V.colwise().minCoeff().transpose();
        hi = volume.V.colwise().maxCoeff().transpose();
      }
      lo -= margin;
      hi += margin;
      std::vector<char> inside(static_cast<std::size_t>(nv), 0);
      cohandle::parallel_for(static_cast<std::size_t>(nv), threads, [&](std::size_t v) {
        const Eigen::Vector3d p = index_.mesh.V.row(static_cast<Eigen::Index>(v)).transpose();
        if ((p.array() < lo.array()).any() || (p.array() > hi.array()).any()) return;
        const std::vector<int>& own = vertex_segments_[v];
        if (std::find(own.begin(), own.end(), static_cast<int>(s)) != own.end()) return;
        if (!use_volume) {
          inside[v] = 1;
          return;
        }
        std::vector<int> all(static_cast<std::size_t>(volume.F.rows()));
        for (std::size_t f = 0; f < all.size(); ++f) all[f] = static_cast<int>(f);
        inside[v] = winding_number(volume, p) > 0.5 || cohandle::deform::distance_to_faces(volume, all, p) <= options_.overlap_margin;
      });
      for (Eigen::Index v = 0; v < nv; ++v) {
        if (inside[static_cast<std::size_t>(v)]) overlap_[s].push_back(static_cast<int>(v));
      }
    }
  }

  cohandle::DeformResult deform(const cohandle::DeformRequest& request, const cohandle::StageContext& context) override {
    cohandle::deform::check_request(index_, request);
    const auto start = Clock::now();
    const cohandle::MatrixX3d& rest = index_.mesh.V;
    const Eigen::Index nv = rest.rows();
    const std::size_t ns = index_.segment_vertices.size();

    // Components with a moving target, and those held by anchors only.
    std::vector<std::vector<int>> targets_of(ns);
    for (std::size_t t = 0; t < request.targets.size(); ++t) {
      targets_of[static_cast<std::size_t>(request.targets[t].segment_index)].push_back(static_cast<int>(t));
    }
    std::vector<std::optional<ComponentField>> field(ns);
    int wheels = 0;
    for (std::size_t s = 0; s < ns; ++s) {
      bool moving = false;
      for (int t : targets_of[s]) moving |= cohandle::deform::moves(request.targets[static_cast<std::size_t>(t)]);
      if (!moving || index_.segment_vertices[s].empty()) continue;
      field[s] = build_field(request, s, targets_of[s]);
      if (field[s]->wheel) ++wheels;
    }

    // Per vertex: its own components' rule (the moving one that moves it most), else, if every
    // component it belongs to is untouched, the overlap rule, else it stays.
    cohandle::DeformResult result;
    result.shape_id = index_.shape_id;
    result.V = rest;
    std::vector<char> how(static_cast<std::size_t>(nv), 0);  // 1 internal, 2 external
    cohandle::parallel_for(static_cast<std::size_t>(nv), context.threads, [&](std::size_t v) {
      const Eigen::Vector3d p = rest.row(static_cast<Eigen::Index>(v)).transpose();
      const std::vector<int>& own = vertex_segments_[v];
      bool any_target = false;
      double best = -1.0;
      Eigen::Vector3d best_position = p;
      for (int s : own) {
        any_target |= !targets_of[static_cast<std::size_t>(s)].empty();
        if (!field[static_cast<std::size_t>(s)]) continue;
        const Eigen::Vector3d q = field[static_cast<std::size_t>(s)]->position(index_, request, options_, p);
        if ((q - p).norm() > best) {
          best = (q - p).norm();
          best_position = q;
        }
      }
      if (best >= 0.0) {
        result.V.row(static_cast<Eigen::Index>(v)) = best_position.transpose();
        how[v] = 1;
        return;
      }
      if (any_target || !options_.external_constraints) return;
      for (std::size_t s = 0; s < ns; ++s) {
        if (!field[s] || std::find(own.begin(), own.end(), static_cast<int>(s)) != own.end()) continue;
        if (!std::binary_search(overlap_[s].begin(), overlap_[s].end(), static_cast<int>(v))) continue;
        const Eigen::Vector3d q = field[s]->position(index_, request, options_, p);
        if ((q - p).norm() > best) {
          best = (q - p).norm();
          best_position = q;
        }
      }
      if (best >= 0.0) {
        result.V.row(static_cast<Eigen::Index>(v)) = best_position.transpose();
        how[v] = 2;
      }
    });

    // The handle surfaces' own vertices go exactly to their targets, except on a wheel, where
    // the wheel rule decides every vertex (on the cylinder it agrees with the transform).
    const std::vector<cohandle::deform::VertexConstraint> constraints = cohandle::deform::constrain_vertices(index_, request);
    std::size_t pinned = 0;
    for (const auto& c : constraints) {
      const int s = request.targets[static_cast<std::size_t>(c.target)].segment_index;
      if (field[static_cast<std::size_t>(s)] && field[static_cast<std::size_t>(s)]->wheel) continue;
      result.V.row(c.vertex) = c.position.transpose();
      ++pinned;
    }
    for (const auto& c : constraints) {
      result.handle_residual = std::max(result.handle_residual, (result.V.row(c.vertex).transpose() - c.position).norm());
    }
    const auto internal = std::count(how.begin(), how.end(), 1);
    const auto external = std::count(how.begin(), how.end(), 2);
    int moving = 0;
    for (const auto& f : field) moving += f.has_value() ? 1 : 0;
    result.converged = true;
    result.solve_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    result.message = "influence: " + std::to_string(moving) + " moving components (" + std::to_string(wheels) +
                     " by the wheel rule), " + std::to_string(internal) + " vertices by internal constraints, " +
                     std::to_string(external) + " by external constraints, " + std::to_string(pinned) +
                     " handle vertices at their targets";
    return result;
  }

 private:
  ComponentField build_field(const cohandle::DeformRequest& request, std::size_t s, const std::vector<int>& targets) const {
    ComponentField f;
    f.segment = static_cast<int>(s);
    f.centroid = centroid_[s];
    const cohandle::SegmentAbstraction& seg = index_.abstraction.segments[s];
    for (int t : targets) {
      const cohandle::SurfaceTarget& target = request.targets[static_cast<std::size_t>(t)];
      if (auto w = wheel_edit(seg.surfaces[static_cast<std::size_t>(target.surface)], target)) f.wheel = w;
    }
    if (f.wheel) return f;
    for (int t : targets) {
      const cohandle::SurfaceTarget& target = request.targets[static_cast<std::size_t>(t)];
      const std::vector<int>& verts = index_.surface_vertices[s][static_cast<std::size_t>(target.surface)];
      ComponentField::Handle h;
      h.target = t;
      if (verts.empty()) {
        h.center = seg.surfaces[static_cast<std::size_t>(target.surface)].centroid;
      } else {
        h.center.setZero();
        for (int v : verts) h.center += index_.mesh.V.row(v).transpose();
        h.center /= static_cast<double>(verts.size());
      }
      f.handles.push_back(h);
    }
    if (f.handles.size() == 1) {
      // HS19 §5.1: the system-anchored handle is the user-editing one's mirror image.
      ComponentField::Handle a;
      a.center = 2.0 * f.centroid - f.handles[0].center;
      f.handles.push_back(a);
    }
    const double fallback = std::max(0.5 * extent_[s], 1e-9);
    if (f.handles.size() == 2) {
      const Eigen::Vector3d d = f.handles[0].center - f.handles[1].center;
      if (d.norm() > 1e-12) f.split_normal = d.normalized();
      for (auto& h : f.handles) {
        const double depth = std::abs((h.center - f.centroid).dot(f.split_normal));
        h.depth = depth > 1e-9 ? depth : fallback;
      }
    } else {
      for (auto& h : f.handles) {
        const double depth = (h.center - f.centroid).norm();
        h.depth = depth > 1e-9 ? depth : fallback;
      }
    }
    // The band's factor from the region's own vertices (HS19: D_min and D_max "within this range").
    std::vector<double> dmin(f.handles.size(), std::numeric_limits<double>::infinity());
    std::vector<double> dmax(f.handles.size(), -1.0);
    for (int v : index_.segment_vertices[s]) {
      const Eigen::Vector3d p = index_.mesh.V.row(v).transpose();
      const std::size_t r = static_cast<std::size_t>(f.region(p));
      const double d = (p - f.handles[r].center).norm() / f.handles[r].depth;
      if (d >= options_.near && d <= options_.far) {
        dmin[r] = std::min(dmin[r], d);
        dmax[r] = std::max(dmax[r], d);
      }
    }
    for (std::size_t h = 0; h < f.handles.size(); ++h) {
      f.handles[h].band_factor = dmax[h] >= 0.0 ? std::min(1.0, 1.0 / (dmin[h] + dmax[h])) : 1.0;
    }
    return f;
  }

  HandleIndex index_;
  InfluenceOptions options_;
  std::vector<Eigen::Vector3d> centroid_, box_min_, box_max_;
  std::vector<double> extent_;
  std::vector<std::vector<int>> vertex_segments_;  // per vertex, the abstraction segments it is in
  std::vector<std::vector<int>> overlap_;          // per component, other components' vertices in its overlap region
};

class InfluenceDeformer : public cohandle::Deformer {
 public:
  explicit InfluenceDeformer(const nlohmann::json& params) {
    options_.match_distance = params.value("match_distance", options_.match_distance);
    options_.near = params.value("near", options_.near);
    options_.far = params.value("far", options_.far);
    options_.overlap = params.value("overlap", options_.overlap);
    if (options_.overlap != "volume" && options_.overlap != "box") {
      throw cohandle::InputError("influence: overlap = '" + options_.overlap + "' must be 'volume' or 'box'");
    }
    options_.overlap_margin = params.value("overlap_margin", options_.overlap_margin);
    options_.external_constraints = params.value("external_constraints", options_.external_constraints);
    if (!(options_.near > 0.0) || !(options_.far > options_.near)) {
      throw cohandle::InputError("influence: need 0 < near < far; got near " + std::to_string(options_.near) +
                                 " and far " + std::to_string(options_.far));
    }
    if (!(options_.match_distance >= 0.0) || !(options_.overlap_margin >= 0.0)) {
      throw cohandle::InputError("influence: match_distance and overlap_margin must be >= 0");
    }
  }

  std::unique_ptr<cohandle::DeformSession> prepare(const cohandle::Shape& shape,
                                                   const cohandle::ShapeSegmentation& segmentation,
                                                   const std::vector<std::string>& segment_names,
                                                   const cohandle::Abstraction& abstraction,
                                                   const cohandle::StageContext& context) override {
    return std::make_unique<InfluenceSession>(cohandle::deform::index_handles(shape, segmentation, segment_names,
                                                                              abstraction, options_.match_distance,
                                                                              context.threads),
                                              options_, context.threads);
  }

 private:
  InfluenceOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("influence", "1.0.0", "He & Sun 2019 component deformation by influence regions") {
  const InfluenceOptions d;
  cohandle::ParamSchema schema;
  schema.add_double("match_distance", d.match_distance,
                    "a handle surface moves the original vertices of its segment within this distance of it", 0.0, {},
                    "fraction of the bbox diagonal");
  schema.add_double("near", d.near, "HS19's first threshold: k = 1 closer to the handle than this", 0.0, {},
                    "handle region depths");
  schema.add_double("far", d.far, "HS19's second threshold: k = 1 / D farther than this", 0.0, {},
                    "handle region depths");
  schema.add_enum("overlap", d.overlap, {"volume", "box"},
                  "a moving component's overlap region: its abstraction volume, or HS19's bounding box");
  schema.add_double("overlap_margin", d.overlap_margin,
                    "the overlap region reaches this far outside the volume or box", 0.0, {},
                    "fraction of the bbox diagonal");
  schema.add_bool("external_constraints", d.external_constraints,
                  "vertices of untouched components in a moving component's box follow it");
  registrar.add<InfluenceDeformer>("influence",
                                   "HS19 §5.2: internal constraints (influence regions split at the centroid, "
                                   "piecewise factor k), external constraints (overlap regions follow), wheel rule "
                                   "p + D·R",
                                   schema);
}
