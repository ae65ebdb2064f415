// The deformers that work on the original mesh, arap and influence, on a hand-made shape: a
// subdivided box body, a cylinder wheel and a small box roof overlapping the body's top, each
// with an abstraction built from the primitive meshes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <algorithm>
#include <map>
#include <memory>
#include <set>
#include <utility>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/geometry/primitive_mesh.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/deformer.h"
#include "support/plugin_stages.h"
#include "support/build_paths.h"

using namespace cohandle;

namespace {

PluginHost& host() {
  static PluginHost h([] {
    PluginHost::Options o;
    o.search_path = {std::string(COHANDLE_BUILD_PLUGIN_DIR) + "/libcohandle-arap.so",
                     std::string(COHANDLE_BUILD_PLUGIN_DIR) + "/libcohandle-influence.so"};
    o.scan_in_child = false;
    return o;
  }());
  return h;
}

std::shared_ptr<Deformer> make_deformer(const std::string& name, const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<Deformer>(host(), StageKind::Deform, name, params);
}

// Splits every triangle in four (shared edge midpoints welded); children keep the parent's part.
PrimitiveMesh subdivide(const PrimitiveMesh& in) {
  PrimitiveMesh out;
  std::map<std::pair<int, int>, int> midpoint;
  std::vector<Eigen::RowVector3d> V;
  for (Eigen::Index i = 0; i < in.mesh.V.rows(); ++i) V.push_back(in.mesh.V.row(i));
  auto mid = [&](int a, int b) {
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    auto it = midpoint.find(key);
    if (it != midpoint.end()) return it->second;
    V.push_back(0.5 * (V[static_cast<std::size_t>(a)] + V[static_cast<std::size_t>(b)]));
    return midpoint[key] = static_cast<int>(V.size()) - 1;
  };
  std::vector<Eigen::RowVector3i> F;
  for (Eigen::Index f = 0; f < in.mesh.F.rows(); ++f) {
    const int a = in.mesh.F(f, 0), b = in.mesh.F(f, 1), c = in.mesh.F(f, 2);
    const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    for (const Eigen::RowVector3i& t : {Eigen::RowVector3i(a, ab, ca), Eigen::RowVector3i(ab, b, bc),
                                        Eigen::RowVector3i(ca, bc, c), Eigen::RowVector3i(ab, bc, ca)}) {
      F.push_back(t);
      out.face_part.push_back(in.face_part[static_cast<std::size_t>(f)]);
    }
  }
  out.mesh.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) out.mesh.V.row(static_cast<Eigen::Index>(i)) = V[i];
  out.mesh.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) out.mesh.F.row(static_cast<Eigen::Index>(i)) = F[i];
  return out;
}

struct Fixture {
  Shape shape;
  ShapeSegmentation segmentation;
  std::vector<std::string> names = {"body", "wheel", "roof"};
  Abstraction abstraction;
  // Per segment, the original vertex range [first, first + count).
  std::vector<std::pair<int, int>> range;
  Cylinder wheel;
};

// Appends `part` as segment `segment` of the shape and its abstraction (volume = the coarse
// primitive mesh, one surface per part, support faces = the original faces of that part).
void add_segment(Fixture& fx, int segment, const PrimitiveMesh& volume, const PrimitiveMesh& original,
                 const Primitive& primitive) {
  Mesh& mesh = fx.shape.mesh;
  const int v0 = static_cast<int>(mesh.V.rows());
  const int f0 = static_cast<int>(mesh.F.rows());
  mesh.V.conservativeResize(v0 + original.mesh.V.rows(), 3);
  mesh.V.bottomRows(original.mesh.V.rows()) = original.mesh.V;
  mesh.F.conservativeResize(f0 + original.mesh.F.rows(), 3);
  mesh.F.bottomRows(original.mesh.F.rows()) = (original.mesh.F.array() + v0).matrix();
  fx.segmentation.face_segment.insert(fx.segmentation.face_segment.end(),
                                      static_cast<std::size_t>(original.mesh.F.rows()), segment);
  fx.range.emplace_back(v0, static_cast<int>(original.mesh.V.rows()));

  SegmentAbstraction seg;
  seg.segment = segment;
  seg.volume = volume.mesh;
  const int parts = primitive_part_count(primitive.kind);
  for (int part = 0; part < parts; ++part) {
    Surface s;
    s.name = fx.names[static_cast<std::size_t>(segment)] + ":" + std::to_string(part);
    s.segment = segment;
    s.primitive = primitive.kind == PrimitiveKind::Box ? "box" : "cylinder";
    const bool radial = primitive.kind == PrimitiveKind::Cylinder && part == 2;
    s.family = radial ? SurfaceFamily::Cylinder : SurfaceFamily::Plane;
    if (radial) {
      const Cylinder& c = primitive.cylinder;
      s.parameters = {c.center.x(), c.center.y(), c.center.z(), c.axis.x(), c.axis.y(), c.axis.z(), c.radius, c.length};
    } else {
      const Eigen::Vector3d n = primitive_part_normal(primitive, part);
      Eigen::Vector3d on = Eigen::Vector3d::Zero();
      int count = 0;
      for (std::size_t f = 0; f < volume.face_part.size(); ++f) {
        if (volume.face_part[f] == part) {
          on += volume.mesh.V.row(volume.mesh.F(static_cast<Eigen::Index>(f), 0)).transpose();
          ++count;
        }
      }
      s.parameters = {n.x(), n.y(), n.z(), n.dot(on / count)};
    }
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    int count = 0;
    for (std::size_t f = 0; f < volume.face_part.size(); ++f) {
      if (volume.face_part[f] != part) continue;
      s.faces.push_back(static_cast<int>(f));
      for (int c = 0; c < 3; ++c) centroid += volume.mesh.V.row(volume.mesh.F(static_cast<Eigen::Index>(f), c)).transpose();
      count += 3;
    }
    s.centroid = centroid / count;
    for (std::size_t f = 0; f < original.face_part.size(); ++f) {
      if (original.face_part[f] == part) s.support_faces.push_back(f0 + static_cast<int>(f));
    }
    seg.surfaces.push_back(s);
  }
  fx.abstraction.segments.push_back(seg);
}

Fixture make_fixture() {
  Fixture fx;
  fx.shape.id = "toy";
  fx.segmentation.shape_id = "toy";
  fx.abstraction.shape_id = "toy";
  Primitive body;
  body.kind = PrimitiveKind::Box;
  body.box.center = Eigen::Vector3d(0.0, 0.0, 0.0);
  body.box.half_extents = Eigen::Vector3d(0.3, 0.1, 0.15);
  body.box.axes = Eigen::Matrix3d::Identity();
  const PrimitiveMesh body_volume = box_mesh(body.box);
  add_segment(fx, 0, body_volume, subdivide(subdivide(subdivide(body_volume))), body);

  Primitive wheel;
  wheel.kind = PrimitiveKind::Cylinder;
  wheel.cylinder.center = Eigen::Vector3d(0.2, -0.2, 0.25);
  wheel.cylinder.axis = Eigen::Vector3d::UnitZ();
  wheel.cylinder.radius = 0.08;
  wheel.cylinder.length = 0.04;
  fx.wheel = wheel.cylinder;
  const PrimitiveMesh wheel_volume = cylinder_mesh(wheel.cylinder, 24);
  add_segment(fx, 1, wheel_volume, subdivide(wheel_volume), wheel);

  Primitive roof;
  roof.kind = PrimitiveKind::Box;
  roof.box.center = Eigen::Vector3d(0.0, 0.15, 0.0);
  roof.box.half_extents = Eigen::Vector3d(0.1, 0.07, 0.1);  // its bottom (y = 0.08) is inside the body
  roof.box.axes = Eigen::Matrix3d::Identity();
  const PrimitiveMesh roof_volume = box_mesh(roof.box);
  add_segment(fx, 2, roof_volume, subdivide(subdivide(roof_volume)), roof);
  return fx;
}

SurfaceTarget target(int segment, int surface, HandleRole role, const Eigen::Affine3d& transform) {
  SurfaceTarget t;
  t.segment_index = segment;
  t.surface = surface;
  t.role = role;
  t.transform = transform;
  return t;
}

Eigen::Affine3d translation(double x, double y, double z) { return Eigen::Affine3d(Eigen::Translation3d(x, y, z)); }

// Original vertices of segment `segment` on the box face with outward axis `axis` and sign.
std::vector<int> on_plane(const Fixture& fx, int segment, int axis, double value) {
  std::vector<int> out;
  const auto [first, count] = fx.range[static_cast<std::size_t>(segment)];
  for (int v = first; v < first + count; ++v) {
    if (std::abs(fx.shape.mesh.V(v, axis) - value) < 1e-12) out.push_back(v);
  }
  return out;
}

double max_row_change(const Fixture& fx, const MatrixX3d& V, int segment) {
  const auto [first, count] = fx.range[static_cast<std::size_t>(segment)];
  return (V.middleRows(first, count) - fx.shape.mesh.V.middleRows(first, count)).cwiseAbs().maxCoeff();
}

struct Prepared {
  Fixture fx;
  std::shared_ptr<Deformer> deformer;
  std::unique_ptr<DeformSession> session;
};

Prepared prepare(const std::string& name, const nlohmann::json& params = nlohmann::json::object(), int threads = 1) {
  Prepared p;
  p.fx = make_fixture();
  p.deformer = make_deformer(name, params);
  StageContext context;
  context.threads = threads;
  p.session = p.deformer->prepare(p.fx.shape, p.fx.segmentation, p.fx.names, p.fx.abstraction, context);
  return p;
}

DeformResult run(Prepared& p, const DeformRequest& request, int threads = 1) {
  StageContext context;
  context.threads = threads;
  return p.session->deform(request, context);
}

// Box part 0 is the +x face, 1 the -x face, 2 +y (CAD-style: primitive_mesh.h).
DeformRequest stretch_body(double dx) {
  DeformRequest r;
  r.targets.push_back(target(0, 0, HandleRole::UserEdited, translation(dx, 0.0, 0.0)));
  r.targets.push_back(target(0, 1, HandleRole::Anchored, Eigen::Affine3d::Identity()));
  return r;
}

void expect_bad_targets_rejected(Prepared& p) {
  auto bad = [&](const SurfaceTarget& t) {
    DeformRequest r;
    r.targets.push_back(t);
    EXPECT_THROW(run(p, r), InputError);
  };
  bad(target(7, 0, HandleRole::UserEdited, translation(0.1, 0, 0)));
  bad(target(-1, 0, HandleRole::UserEdited, translation(0.1, 0, 0)));
  bad(target(0, 6, HandleRole::UserEdited, translation(0.1, 0, 0)));
  bad(target(0, 0, HandleRole::UserEdited, translation(std::numeric_limits<double>::quiet_NaN(), 0, 0)));
  SurfaceTarget missing_vertex = target(0, 0, HandleRole::UserEdited, Eigen::Affine3d::Identity());
  missing_vertex.vertex_targets.emplace_back(99, Eigen::Vector3d::Zero());
  bad(missing_vertex);
  SurfaceTarget nan_vertex = target(0, 0, HandleRole::UserEdited, Eigen::Affine3d::Identity());
  nan_vertex.vertex_targets.emplace_back(0, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0));
  bad(nan_vertex);
}

}  // namespace

TEST(ArapDeformer, moving_a_face_moves_its_vertices_by_the_target_and_keeps_anchors) {
  Prepared p = prepare("arap");
  const DeformResult r = run(p, stretch_body(0.06));
  ASSERT_EQ(r.V.rows(), p.fx.shape.mesh.V.rows());
  EXPECT_EQ(r.shape_id, "toy");
  const std::vector<int> moved = on_plane(p.fx, 0, 0, 0.3);
  const std::vector<int> held = on_plane(p.fx, 0, 0, -0.3);
  ASSERT_GT(moved.size(), 10u);
  for (int v : moved) EXPECT_NEAR((r.V.row(v) - p.fx.shape.mesh.V.row(v) - Eigen::RowVector3d(0.06, 0, 0)).norm(), 0.0, 1e-12);
  for (int v : held) EXPECT_EQ(r.V.row(v), p.fx.shape.mesh.V.row(v));
  // The body's other vertices stretch between the two faces.
  const std::vector<int> middle = on_plane(p.fx, 0, 0, 0.0);
  ASSERT_FALSE(middle.empty());
  for (int v : middle) {
    EXPECT_GT(r.V(v, 0), 0.0);
    EXPECT_LT(r.V(v, 0), 0.06);
  }
  EXPECT_EQ(max_row_change(p.fx, r.V, 1), 0.0);  // untouched wheel
  EXPECT_EQ(max_row_change(p.fx, r.V, 2), 0.0);  // untouched roof (a separate part)
  EXPECT_LT(r.handle_residual, 1e-12);
  EXPECT_GT(r.iterations, 0);
  EXPECT_TRUE(r.V.allFinite());
}

TEST(ArapDeformer, repeated_requests_reuse_the_factorisation) {
  Prepared p = prepare("arap");
  const DeformResult first = run(p, stretch_body(0.02));
  EXPECT_NE(first.message.find("factorisation computed (factorisations 1, solves 1)"), std::string::npos) << first.message;
  const DeformResult drag = run(p, stretch_body(0.04));  // same handles, new targets: a drag
  EXPECT_NE(drag.message.find("factorisation reused (factorisations 1, solves 2)"), std::string::npos) << drag.message;
  EXPECT_EQ(drag.precompute_seconds, 0.0);
  DeformRequest other;
  other.targets.push_back(target(0, 2, HandleRole::UserEdited, translation(0.0, 0.03, 0.0)));
  const DeformResult next = run(p, other);
  EXPECT_NE(next.message.find("factorisation computed (factorisations 2, solves 3)"), std::string::npos) << next.message;
}

// A matched vertex moves by the displacement interpolated on its nearest volume triangle of the
// surface: a corner's target moves that corner, halfway along an edge from it half as far.
TEST(ArapDeformer, vertex_targets_move_the_original_vertices_by_interpolation) {
  Prepared p = prepare("arap");
  const Mesh& volume = p.fx.abstraction.segments[0].volume;
  // The +x face's corner (0.3, 0.1, 0.15) of the coarse volume moves by +0.05 in y.
  int corner = -1;
  for (Eigen::Index v = 0; v < volume.V.rows(); ++v) {
    if ((volume.V.row(v) - Eigen::RowVector3d(0.3, 0.1, 0.15)).norm() < 1e-12) corner = static_cast<int>(v);
  }
  ASSERT_GE(corner, 0);
  SurfaceTarget t = target(0, 0, HandleRole::UserEdited, Eigen::Affine3d::Identity());
  t.vertex_targets.emplace_back(corner, volume.V.row(corner).transpose() + Eigen::Vector3d(0, 0.05, 0));
  DeformRequest r;
  r.targets.push_back(t);
  r.targets.push_back(target(0, 1, HandleRole::Anchored, Eigen::Affine3d::Identity()));
  const DeformResult out = run(p, r);
  int original_corner = -1;
  for (Eigen::Index v = 0; v < p.fx.shape.mesh.V.rows(); ++v) {
    if ((p.fx.shape.mesh.V.row(v) - Eigen::RowVector3d(0.3, 0.1, 0.15)).norm() < 1e-12) original_corner = static_cast<int>(v);
  }
  ASSERT_GE(original_corner, 0);
  EXPECT_NEAR(out.V(original_corner, 1), 0.15, 1e-12);
  int edge_middle = -1;
  for (Eigen::Index v = 0; v < p.fx.shape.mesh.V.rows(); ++v) {
    if ((p.fx.shape.mesh.V.row(v) - Eigen::RowVector3d(0.3, 0.1, 0.0)).norm() < 1e-12) edge_middle = static_cast<int>(v);
  }
  ASSERT_GE(edge_middle, 0);
  EXPECT_NEAR(out.V(edge_middle, 1), 0.125, 1e-12);
  // The opposite corner of the face has weight 0 for the moved one: it stays (identity).
  int centre = -1;
  for (int v : on_plane(p.fx, 0, 0, 0.3)) {
    if (std::abs(p.fx.shape.mesh.V(v, 1) + 0.1) < 1e-12 && std::abs(p.fx.shape.mesh.V(v, 2) + 0.15) < 1e-12) centre = v;
  }
  ASSERT_GE(centre, 0);
  EXPECT_EQ(out.V.row(centre), p.fx.shape.mesh.V.row(centre));
}

TEST(ArapDeformer, same_result_for_one_and_two_threads) {
  Prepared p1 = prepare("arap", nlohmann::json::object(), 1);
  Prepared p2 = prepare("arap", nlohmann::json::object(), 2);
  const DeformResult a = run(p1, stretch_body(0.05), 1);
  const DeformResult b = run(p2, stretch_body(0.05), 2);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.energy, b.energy);
}

TEST(ArapDeformer, bad_targets_are_input_errors) {
  Prepared p = prepare("arap");
  expect_bad_targets_rejected(p);
}

TEST(ArapDeformer, bad_preparation_input_is_an_input_error) {
  Fixture fx = make_fixture();
  auto deformer = make_deformer("arap");
  StageContext context;
  ShapeSegmentation short_segmentation = fx.segmentation;
  short_segmentation.face_segment.pop_back();
  EXPECT_THROW(deformer->prepare(fx.shape, short_segmentation, fx.names, fx.abstraction, context), InputError);
  Abstraction bad_support = fx.abstraction;
  bad_support.segments[0].surfaces[0].support_faces.push_back(1000000);
  EXPECT_THROW(deformer->prepare(fx.shape, fx.segmentation, fx.names, bad_support, context), InputError);
}

TEST(InfluenceDeformer, edited_face_follows_anchor_side_stays_untouched_segments_stay) {
  Prepared p = prepare("influence", {{"external_constraints", false}});
  const DeformResult r = run(p, stretch_body(0.06));
  const std::vector<int> moved = on_plane(p.fx, 0, 0, 0.3);
  ASSERT_GT(moved.size(), 10u);
  for (int v : moved) EXPECT_NEAR((r.V.row(v) - p.fx.shape.mesh.V.row(v) - Eigen::RowVector3d(0.06, 0, 0)).norm(), 0.0, 1e-12);
  // The anchor's side of the centroid plane (x < 0) stays; the edited side moves along x only,
  // by the influence factor k in (0, 1].
  const auto [first, count] = p.fx.range[0];
  for (int v = first; v < first + count; ++v) {
    const Eigen::RowVector3d d = r.V.row(v) - p.fx.shape.mesh.V.row(v);
    if (p.fx.shape.mesh.V(v, 0) < -1e-9) {
      EXPECT_EQ(d.norm(), 0.0) << "vertex " << v;
    } else if (p.fx.shape.mesh.V(v, 0) > 1e-9) {  // on the plane itself either side may win
      EXPECT_GT(d.x(), 0.0) << "vertex " << v;
      EXPECT_LE(d.x(), 0.06 + 1e-12);
      EXPECT_NEAR(d.y(), 0.0, 1e-15);
    }
  }
  EXPECT_EQ(max_row_change(p.fx, r.V, 1), 0.0);
  EXPECT_EQ(max_row_change(p.fx, r.V, 2), 0.0);
  EXPECT_LT(r.handle_residual, 1e-12);
  EXPECT_TRUE(r.converged);
}

TEST(InfluenceDeformer, without_an_anchor_the_mirrored_handle_holds_the_far_side) {
  Prepared p = prepare("influence", {{"external_constraints", false}});
  DeformRequest r;
  r.targets.push_back(target(0, 0, HandleRole::UserEdited, translation(0.06, 0.0, 0.0)));
  const DeformResult out = run(p, r);
  for (int v : on_plane(p.fx, 0, 0, -0.3)) EXPECT_EQ(out.V.row(v), p.fx.shape.mesh.V.row(v));
  for (int v : on_plane(p.fx, 0, 0, 0.3)) EXPECT_NEAR(out.V(v, 0), 0.36, 1e-12);
}

TEST(InfluenceDeformer, overlap_region_of_an_untouched_component_follows_the_moving_one) {
  DeformRequest r;
  r.targets.push_back(target(0, 2, HandleRole::UserEdited, translation(0.0, 0.05, 0.0)));  // body top up
  r.targets.push_back(target(0, 3, HandleRole::Anchored, Eigen::Affine3d::Identity()));    // body bottom stays
  for (const char* overlap : {"volume", "box"}) {
    Prepared p = prepare("influence", {{"overlap", overlap}});
    const DeformResult out = run(p, r);
    const std::vector<int> roof_bottom = on_plane(p.fx, 2, 1, 0.08);  // inside the body
    const std::vector<int> roof_top = on_plane(p.fx, 2, 1, 0.22);     // outside it
    ASSERT_FALSE(roof_bottom.empty());
    ASSERT_FALSE(roof_top.empty());
    for (int v : roof_bottom) {
      const double dy = out.V(v, 1) - p.fx.shape.mesh.V(v, 1);
      EXPECT_GT(dy, 0.0) << overlap << " vertex " << v;
      EXPECT_LE(dy, 0.05 + 1e-12);
    }
    for (int v : roof_top) EXPECT_EQ(out.V.row(v), p.fx.shape.mesh.V.row(v)) << overlap;
    EXPECT_EQ(max_row_change(p.fx, out.V, 1), 0.0) << overlap;  // the wheel is outside the body
    EXPECT_NE(out.message.find("by external constraints"), std::string::npos);
  }
  Prepared off = prepare("influence", {{"external_constraints", false}});
  EXPECT_EQ(max_row_change(off.fx, run(off, r).V, 2), 0.0);
}

TEST(InfluenceDeformer, wheel_rule_moves_every_vertex_out_by_the_radius_increase) {
  Prepared p = prepare("influence");
  const Cylinder& c = p.fx.wheel;
  // Scale across the axis by 1.25 about the wheel's axis: R = 0.25 r.
  const Eigen::Matrix3d aa = c.axis * c.axis.transpose();
  Eigen::Affine3d scale = Eigen::Affine3d::Identity();
  scale.linear() = 1.25 * (Eigen::Matrix3d::Identity() - aa) + aa;
  const Eigen::Affine3d T = Eigen::Translation3d(c.center) * scale * Eigen::Translation3d(-c.center);
  DeformRequest r;
  r.targets.push_back(target(1, 2, HandleRole::UserEdited, T));
  const DeformResult out = run(p, r);
  const double R = 0.25 * c.radius;
  const auto [first, count] = p.fx.range[1];
  int rim = 0, hub = 0;
  for (int v = first; v < first + count; ++v) {
    const Eigen::Vector3d q = p.fx.shape.mesh.V.row(v).transpose() - c.center;
    const Eigen::Vector3d across = q - q.dot(c.axis) * c.axis;
    const Eigen::Vector3d moved = out.V.row(v).transpose() - c.center;
    const Eigen::Vector3d moved_across = moved - moved.dot(c.axis) * c.axis;
    EXPECT_NEAR(moved.dot(c.axis), q.dot(c.axis), 1e-12);  // the width is kept
    if (across.norm() < 1e-12) {
      EXPECT_LT(moved_across.norm(), 1e-12);  // the centre has no direction: it stays
      ++hub;
    } else {
      EXPECT_NEAR(moved_across.norm(), across.norm() + R, 1e-12) << "vertex " << v;  // p + D·R
      EXPECT_NEAR(moved_across.normalized().dot(across.normalized()), 1.0, 1e-12);
      if (std::abs(across.norm() - c.radius) < 1e-12) ++rim;
    }
  }
  EXPECT_EQ(hub, 2);
  EXPECT_GT(rim, 24);
  EXPECT_NE(out.message.find("1 by the wheel rule"), std::string::npos) << out.message;
  // The body is outside the wheel's box and stays.
  EXPECT_EQ(max_row_change(p.fx, out.V, 0), 0.0);
}

TEST(InfluenceDeformer, anchored_only_components_stay) {
  Prepared p = prepare("influence");
  DeformRequest r;
  r.targets.push_back(target(0, 0, HandleRole::Anchored, Eigen::Affine3d::Identity()));
  const DeformResult out = run(p, r);
  EXPECT_EQ(out.V, p.fx.shape.mesh.V);
}

TEST(InfluenceDeformer, same_result_for_one_and_two_threads) {
  Prepared p1 = prepare("influence", nlohmann::json::object(), 1);
  Prepared p2 = prepare("influence", nlohmann::json::object(), 2);
  DeformRequest r = stretch_body(0.05);
  r.targets.push_back(target(0, 2, HandleRole::SystemSet, translation(0.0, 0.02, 0.0)));
  EXPECT_EQ(run(p1, r, 1).V, run(p2, r, 2).V);
}

TEST(InfluenceDeformer, bad_targets_are_input_errors) {
  Prepared p = prepare("influence");
  expect_bad_targets_rejected(p);
}

TEST(InfluenceDeformer, bad_parameters_are_refused) {
  EXPECT_ANY_THROW(make_deformer("influence", {{"near", 0.5}, {"far", 0.4}}));
  EXPECT_ANY_THROW(make_deformer("influence", {{"overlap", "sphere"}}));
}

namespace {

// A generated car (multi-part: body, wheels, ... as separate components) segmented by its part
// labels and abstracted by the primitive-fit plugin: the deformers on real pipeline products.
struct GeneratedCar {
  Shape shape;
  ShapeSegmentation segmentation;
  std::vector<std::string> names;
  Abstraction abstraction;
};

GeneratedCar generated_car() {
  GeneratedCar car;
  GenerateOptions options;
  options.family = "cars";
  options.count = 1;
  options.seed = 4;
  options.threads = 1;
  car.shape = generate_collection(options).shapes.at(0);
  std::set<std::string> names(car.shape.mesh.labels.begin(), car.shape.mesh.labels.end());
  car.names.assign(names.begin(), names.end());
  car.segmentation.shape_id = car.shape.id;
  for (const std::string& label : car.shape.mesh.labels) {
    car.segmentation.face_segment.push_back(
        static_cast<int>(std::lower_bound(car.names.begin(), car.names.end(), label) - car.names.begin()));
  }
  PluginHost::Options o;
  o.search_path = {std::string(COHANDLE_BUILD_PLUGIN_DIR) + "/libcohandle-primitive-fit.so"};
  o.scan_in_child = false;
  PluginHost abstractor_host(o);
  auto abstractor = std::dynamic_pointer_cast<Abstractor>(
      abstractor_host.create(StageKind::Abstract, "primitive-fit", nlohmann::json::object()));
  car.abstraction = abstractor->abstract(car.shape, car.segmentation, car.names, StageContext{});
  return car;
}

// The plane surface with the most support faces: a big flat panel of the car.
std::pair<int, int> biggest_plane(const Abstraction& a) {
  std::pair<int, int> best{-1, -1};
  std::size_t most = 0;
  for (std::size_t s = 0; s < a.segments.size(); ++s) {
    for (std::size_t j = 0; j < a.segments[s].surfaces.size(); ++j) {
      const Surface& surface = a.segments[s].surfaces[j];
      if (surface.family == SurfaceFamily::Plane && surface.support_faces.size() > most) {
        most = surface.support_faces.size();
        best = {static_cast<int>(s), static_cast<int>(j)};
      }
    }
  }
  return best;
}

}  // namespace

TEST(ArapDeformer, generated_car_moves_one_panel_and_keeps_the_other_segments) {
  const GeneratedCar car = generated_car();
  const auto [segment, surface] = biggest_plane(car.abstraction);
  ASSERT_GE(segment, 0);
  const Surface& panel = car.abstraction.segments[static_cast<std::size_t>(segment)].surfaces[static_cast<std::size_t>(surface)];
  const Eigen::Vector3d shift = 0.02 * panel.normal.normalized();
  for (const std::string& name : {std::string("arap"), std::string("influence")}) {
    auto deformer = make_deformer(name, {{"match_distance", 0.02}});
    auto session = deformer->prepare(car.shape, car.segmentation, car.names, car.abstraction, StageContext{});
    DeformRequest request;
    request.targets.push_back(target(segment, surface, HandleRole::UserEdited,
                                     Eigen::Affine3d(Eigen::Translation3d(shift))));
    const DeformResult r = session->deform(request, StageContext{});
    RecordProperty(name + "_message", r.message);
    ASSERT_EQ(r.V.rows(), car.shape.mesh.V.rows()) << name;
    EXPECT_TRUE(r.V.allFinite()) << name;
    EXPECT_LT(r.handle_residual, 1e-9) << name << ": " << r.message;
    // Some vertices moved by the full shift; none of another segment moved unless shared.
    const int seg_id = car.abstraction.segments[static_cast<std::size_t>(segment)].segment;
    std::vector<char> in_segment(static_cast<std::size_t>(r.V.rows()), 0);
    for (Eigen::Index f = 0; f < car.shape.mesh.F.rows(); ++f) {
      if (car.segmentation.face_segment[static_cast<std::size_t>(f)] != seg_id) continue;
      for (int c = 0; c < 3; ++c) in_segment[static_cast<std::size_t>(car.shape.mesh.F(f, c))] = 1;
    }
    int full = 0;
    for (Eigen::Index v = 0; v < r.V.rows(); ++v) {
      const Eigen::Vector3d d = (r.V.row(v) - car.shape.mesh.V.row(v)).transpose();
      if ((d - shift).norm() < 1e-9) ++full;
      if (name == "arap" && !in_segment[static_cast<std::size_t>(v)]) {
        EXPECT_EQ(d.norm(), 0.0) << name << " vertex " << v;
      }
    }
    EXPECT_GT(full, 3) << name << ": " << r.message;
  }
}
