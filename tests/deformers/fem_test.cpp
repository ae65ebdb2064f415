// The fem deformer (YK14 §5), loaded from the build's plugin folder, on hand-made box volumes.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/geometry/primitive_mesh.h"
#include "cohandle/params/resolve_params.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/deformer.h"
#include "support/plugin_stages.h"

using namespace cohandle;

namespace {

PluginHost& host() { return test::build_plugin_host("libcohandle-fem.so"); }

std::shared_ptr<Deformer> make_fem(const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<Deformer>(host(), StageKind::Deform, "fem", params);
}

// Box parts (primitive_mesh.h): 2i is the face with outward normal +axis i, 2i + 1 with -axis i.
constexpr int kPlusX = 0, kMinusX = 1, kPlusY = 2, kMinusY = 3, kPlusZ = 4;

// Appends `part` to `mesh`; returns the index of its first vertex.
int append(Mesh& mesh, const Mesh& part) {
  const Eigen::Index v0 = mesh.V.rows();
  const Eigen::Index f0 = mesh.F.rows();
  mesh.V.conservativeResize(v0 + part.V.rows(), 3);
  mesh.V.bottomRows(part.V.rows()) = part.V;
  mesh.F.conservativeResize(f0 + part.F.rows(), 3);
  mesh.F.bottomRows(part.F.rows()) = (part.F.array() + static_cast<int>(v0)).matrix();
  return static_cast<int>(v0);
}

// An (nu + 1) x (nv + 1) grid of points origin + i/nu · u + j/nv · w, triangulated so that its
// normal is u x w.
Mesh grid(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& w, int nu, int nv) {
  Mesh m;
  m.V.resize((nu + 1) * (nv + 1), 3);
  for (int i = 0; i <= nu; ++i)
    for (int j = 0; j <= nv; ++j) {
      m.V.row(i * (nv + 1) + j) = (origin + u * i / nu + w * j / nv).transpose();
    }
  m.F.resize(2 * nu * nv, 3);
  int f = 0;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const int a = i * (nv + 1) + j, b = (i + 1) * (nv + 1) + j, c = (i + 1) * (nv + 1) + j + 1, d = i * (nv + 1) + j + 1;
      m.F.row(f++) << a, b, c;
      m.F.row(f++) << a, c, d;
    }
  return m;
}

// The surface of the box [lo, hi] as six outward-facing grids of n x n quads (not welded).
Mesh grid_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n) {
  Mesh m;
  const Eigen::Vector3d e = hi - lo;
  const Eigen::Vector3d x(e(0), 0, 0), y(0, e(1), 0), z(0, 0, e(2));
  append(m, grid(lo + x, y, z, n, n));  // +x
  append(m, grid(lo, z, y, n, n));      // -x
  append(m, grid(lo + y, z, x, n, n));  // +y
  append(m, grid(lo, x, z, n, n));      // -y
  append(m, grid(lo + z, x, y, n, n));  // +z
  append(m, grid(lo, y, x, n, n));      // -z
  return m;
}

// One segment's abstraction: the box [lo, hi] with its six faces as surfaces.
SegmentAbstraction box_abstraction(int segment, const std::string& name, const Eigen::Vector3d& lo,
                                   const Eigen::Vector3d& hi) {
  OrientedBox box;
  box.center = 0.5 * (lo + hi);
  box.half_extents = 0.5 * (hi - lo);
  box.axes = Eigen::Matrix3d::Identity();
  const PrimitiveMesh pm = box_mesh(box);
  SegmentAbstraction s;
  s.segment = segment;
  s.volume = pm.mesh;
  s.coverage = 1.0;
  const char* tags[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  s.surfaces.resize(6);
  for (int p = 0; p < 6; ++p) {
    s.surfaces[static_cast<std::size_t>(p)].name = name + ":" + tags[p];
    s.surfaces[static_cast<std::size_t>(p)].segment = segment;
    s.surfaces[static_cast<std::size_t>(p)].family = SurfaceFamily::Plane;
    s.surfaces[static_cast<std::size_t>(p)].primitive = "box";
  }
  for (std::size_t f = 0; f < pm.face_part.size(); ++f) s.surfaces[static_cast<std::size_t>(pm.face_part[f])].faces.push_back(static_cast<int>(f));
  return s;
}

struct Fixture {
  Shape shape;
  ShapeSegmentation segmentation;
  std::vector<std::string> names;
  Abstraction abstraction;
};

// A box body whose original mesh is the tessellated surface of its abstraction box.
Fixture box_fixture() {
  Fixture fx;
  const Eigen::Vector3d lo(-0.3, -0.2, -0.1), hi(0.3, 0.2, 0.1);
  fx.shape.id = "box";
  fx.shape.mesh = grid_box(lo, hi, 8);
  fx.names = {"body"};
  fx.segmentation.shape_id = "box";
  fx.segmentation.face_segment.assign(static_cast<std::size_t>(fx.shape.mesh.F.rows()), 0);
  fx.abstraction.shape_id = "box";
  fx.abstraction.segments.push_back(box_abstraction(0, "body", lo, hi));
  return fx;
}

SurfaceTarget translate(int surface, const Eigen::Vector3d& t, HandleRole role = HandleRole::UserEdited) {
  SurfaceTarget target;
  target.segment_index = 0;
  target.surface = surface;
  target.role = role;
  target.transform = Eigen::Translation3d(t);
  return target;
}

SurfaceTarget anchor(int surface) { return translate(surface, Eigen::Vector3d::Zero(), HandleRole::Anchored); }

// A box segment "housing" whose volume has the given corners (box_mesh's order: corner c is on the
// + side of local axis k when bit k of c is set) with its six faces as surfaces (box_mesh's parts),
// and as original mesh the six faces as n x n grids, each moved `offset` outward along its normal.
Fixture parallelepiped_fixture(const std::array<Eigen::Vector3d, 8>& corners, int n, double offset) {
  Fixture fx;
  fx.shape.id = "car";
  fx.names = {"housing"};
  fx.abstraction.shape_id = "car";
  fx.abstraction.segments.push_back(box_abstraction(0, "housing", Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
  Mesh& volume = fx.abstraction.segments[0].volume;
  for (int c = 0; c < 8; ++c) volume.V.row(c) = corners[static_cast<std::size_t>(c)].transpose();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      const auto corner = [&](int sj, int sk) {
        return corners[static_cast<std::size_t>(((side == 0 ? 1 : 0) << i) | (sj << j) | (sk << k))];
      };
      Eigen::Vector3d u = corner(1, 0) - corner(0, 0), w = corner(0, 1) - corner(0, 0);
      if (side == 1) std::swap(u, w);
      Mesh face = grid(corner(0, 0), u, w, n, n);
      const Eigen::RowVector3d out = u.cross(w).normalized().transpose() * offset;
      face.V.rowwise() += out;
      append(fx.shape.mesh, face);
    }
  }
  fx.segmentation.shape_id = "car";
  fx.segmentation.face_segment.assign(static_cast<std::size_t>(fx.shape.mesh.F.rows()), 0);
  return fx;
}

std::unique_ptr<DeformSession> prepare(const Fixture& fx, const nlohmann::json& params = nlohmann::json::object(),
                                       int threads = 1) {
  StageContext context;
  context.threads = threads;
  return make_fem(params)->prepare(fx.shape, fx.segmentation, fx.names, fx.abstraction, context);
}

DeformResult run(DeformSession& session, const DeformRequest& request) {
  return session.deform(request, StageContext{});
}

}  // namespace

TEST(Fem, translated_face_moves_exactly_and_the_anchored_face_stays) {
  const Fixture fx = box_fixture();
  for (const bool keep_boundary : {false, true}) {
    SCOPED_TRACE(keep_boundary ? "keep_boundary" : "Steiner points on the boundary");
    auto session = prepare(fx, {{"keep_boundary", keep_boundary}});
    const Eigen::Vector3d t(0.0, 0.05, 0.02);
    const DeformResult r = run(*session, {{translate(kPlusY, t), anchor(kMinusY)}});
    ASSERT_EQ(r.V.rows(), fx.shape.mesh.V.rows());
    EXPECT_GT(r.tets, 0);
    EXPECT_EQ(r.inverted_tets, 0);
    EXPECT_LT(r.handle_residual, 1e-12);
    EXPECT_EQ(r.outside_vertices, 0);
    int on_plus = 0, on_minus = 0, moved_inside = 0;
    for (Eigen::Index v = 0; v < r.V.rows(); ++v) {
      const Eigen::RowVector3d p = fx.shape.mesh.V.row(v);
      const Eigen::RowVector3d d = r.V.row(v) - p;
      if (std::abs(p(1) - 0.2) < 1e-12) {
        ++on_plus;
        EXPECT_NEAR((d - t.transpose()).norm(), 0.0, 1e-9) << "vertex " << v;
      } else if (std::abs(p(1) + 0.2) < 1e-12) {
        ++on_minus;
        EXPECT_NEAR(d.norm(), 0.0, 1e-9) << "vertex " << v;
      } else if (d.norm() > 1e-3) {
        ++moved_inside;
      }
    }
    EXPECT_GT(on_plus, 0);
    EXPECT_GT(on_minus, 0);
    EXPECT_GT(moved_inside, 0);  // the free sides follow
    EXPECT_GT(r.volume_change, 0.0);
  }
}

TEST(Fem, rigid_translation_of_every_constraint_translates_the_whole_segment) {
  const Fixture fx = box_fixture();
  for (const std::string material : {"vulnerability", "homogeneous"}) {
    auto session = prepare(fx, {{"material", material}});
    const Eigen::Vector3d t(0.03, -0.01, 0.07);
    const DeformResult r = run(*session, {{translate(kPlusY, t), translate(kMinusY, t)}});
    for (Eigen::Index v = 0; v < r.V.rows(); ++v) {
      EXPECT_NEAR((r.V.row(v) - fx.shape.mesh.V.row(v) - t.transpose()).norm(), 0.0, 1e-9) << material << " " << v;
    }
    EXPECT_NEAR(r.volume_change, 0.0, 1e-9);
    EXPECT_NEAR(r.salient_distortion, 0.0, 1e-9);
  }
}

TEST(Fem, factorisation_is_reused_for_the_same_constrained_vertices) {
  const Fixture fx = box_fixture();
  auto session = prepare(fx);
  const DeformResult first = run(*session, {{translate(kPlusY, {0, 0.02, 0}), anchor(kMinusY)}});
  EXPECT_EQ(first.factorizations, 1);
  // Dragging: same handles, new values.
  const DeformResult drag = run(*session, {{translate(kPlusY, {0, 0.04, 0.01}), anchor(kMinusY)}});
  EXPECT_EQ(drag.factorizations, 0);
  EXPECT_GT((drag.V - first.V).norm(), 1e-3);
  // Another handle: a new set of constrained vertices.
  const DeformResult other = run(*session, {{translate(kPlusX, {0.03, 0, 0}), anchor(kMinusX)}});
  EXPECT_EQ(other.factorizations, 1);
  // Back to the first handles: still cached.
  const DeformResult again = run(*session, {{translate(kPlusY, {0, 0.02, 0}), anchor(kMinusY)}});
  EXPECT_EQ(again.factorizations, 0);
  EXPECT_EQ(again.V, first.V);
  // With a cache of one, going back recomputes.
  auto small = prepare(fx, {{"factorization_cache", 1}});
  EXPECT_EQ(run(*small, {{translate(kPlusY, {0, 0.02, 0}), anchor(kMinusY)}}).factorizations, 1);
  EXPECT_EQ(run(*small, {{translate(kPlusX, {0.03, 0, 0}), anchor(kMinusX)}}).factorizations, 1);
  EXPECT_EQ(run(*small, {{translate(kPlusY, {0, 0.02, 0}), anchor(kMinusY)}}).factorizations, 1);
}

TEST(Fem, extreme_edit_reports_inverted_tets) {
  const Fixture fx = box_fixture();
  auto session = prepare(fx);
  // The +y face pushed through the anchored -y face.
  const DeformResult r = run(*session, {{translate(kPlusY, {0, -0.7, 0}), anchor(kMinusY)}});
  EXPECT_GT(r.inverted_tets, 0);
  EXPECT_NE(r.message.find("inverted"), std::string::npos) << r.message;
  const DeformResult mild = run(*session, {{translate(kPlusY, {0, -0.05, 0}), anchor(kMinusY)}});
  EXPECT_EQ(mild.inverted_tets, 0);
}

TEST(Fem, bad_targets_are_input_errors) {
  const Fixture fx = box_fixture();
  auto session = prepare(fx);
  SurfaceTarget bad_segment = translate(kPlusY, {0, 0.1, 0});
  bad_segment.segment_index = 3;
  EXPECT_THROW(run(*session, {{bad_segment}}), InputError);
  EXPECT_THROW(run(*session, {{translate(17, {0, 0.1, 0})}}), InputError);
  SurfaceTarget bad_vertex = translate(kPlusY, {0, 0.1, 0});
  bad_vertex.vertex_targets.push_back({99, Eigen::Vector3d::Zero()});
  EXPECT_THROW(run(*session, {{bad_vertex}}), InputError);
  SurfaceTarget nan_target = translate(kPlusY, {0, 0.1, 0});
  nan_target.vertex_targets.push_back({0, Eigen::Vector3d(std::nan(""), 0, 0)});
  EXPECT_THROW(run(*session, {{nan_target}}), InputError);
  EXPECT_THROW(run(*session, {{translate(kPlusY, {std::nan(""), 0, 0})}}), InputError);
  try {
    run(*session, {{bad_segment}});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("box"), std::string::npos) << e.what();
  }
}

TEST(Fem, explicit_vertex_targets_override_the_transform) {
  const Fixture fx = box_fixture();
  auto session = prepare(fx);
  SurfaceTarget top = translate(kPlusY, Eigen::Vector3d::Zero());
  // Lift one corner of the +y face only.
  const SegmentAbstraction& s = fx.abstraction.segments[0];
  const int corner = s.volume.F(s.surfaces[kPlusY].faces.front(), 0);
  const Eigen::Vector3d p = s.volume.V.row(corner).transpose();
  top.vertex_targets.push_back({corner, p + Eigen::Vector3d(0, 0.05, 0)});
  const DeformResult r = run(*session, {{top, anchor(kMinusY)}});
  // The original vertex at that corner (on the +y face) moves by the corner's displacement.
  bool found = false;
  for (Eigen::Index v = 0; v < r.V.rows(); ++v) {
    if ((fx.shape.mesh.V.row(v).transpose() - p).norm() < 1e-12) {
      found = true;
      EXPECT_NEAR((r.V.row(v).transpose() - p - Eigen::Vector3d(0, 0.05, 0)).norm(), 0.0, 1e-9);
    }
  }
  EXPECT_TRUE(found);
}

TEST(Fem, invalid_volume_is_an_input_error_naming_shape_and_segment) {
  Fixture fx = box_fixture();
  Mesh& volume = fx.abstraction.segments[0].volume;
  volume.F.conservativeResize(volume.F.rows() - 1, 3);  // no longer closed
  try {
    prepare(fx);
    FAIL() << "prepare accepted an open volume";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'box'"), std::string::npos) << what;
    EXPECT_NE(what.find("'body'"), std::string::npos) << what;
  }
}

TEST(Fem, self_intersecting_volume_is_an_input_error) {
  Fixture fx = box_fixture();
  // Two interpenetrating boxes with one corner at exactly the same position: one piece of the
  // volume, closed and oriented, but TetGen refuses it.
  OrientedBox other;
  other.center = Eigen::Vector3d(0.1, 0.05, 0.02);
  other.half_extents = Eigen::Vector3d(0.3, 0.2, 0.1);
  other.axes = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  SegmentAbstraction& s = fx.abstraction.segments[0];
  const int f0 = static_cast<int>(s.volume.F.rows());
  const int v0 = append(s.volume, box_mesh(other).mesh);
  s.volume.V.row(v0) = s.volume.V.row(7);
  for (int f = f0; f < s.volume.F.rows(); ++f) s.surfaces[0].faces.push_back(f);
  try {
    prepare(fx);
    FAIL() << "prepare accepted a self-intersecting volume";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'body'"), std::string::npos) << what;
    EXPECT_NE(what.find("intersects itself"), std::string::npos) << what;
  }
}

TEST(Fem, segments_without_targets_stay_in_place) {
  Fixture fx = box_fixture();
  // A second box, the roof, above the body.
  const Eigen::Vector3d lo(-0.2, -0.15, 0.15), hi(0.2, 0.15, 0.3);
  const int v0 = append(fx.shape.mesh, grid_box(lo, hi, 4));
  fx.names.push_back("roof");
  fx.segmentation.face_segment.resize(static_cast<std::size_t>(fx.shape.mesh.F.rows()), 1);
  fx.abstraction.segments.push_back(box_abstraction(1, "roof", lo, hi));
  auto session = prepare(fx);
  const DeformResult r = run(*session, {{translate(kPlusY, {0, 0.05, 0}), anchor(kMinusY)}});
  EXPECT_EQ(r.V.bottomRows(r.V.rows() - v0), fx.shape.mesh.V.bottomRows(r.V.rows() - v0));
  EXPECT_GT((r.V.topRows(v0) - fx.shape.mesh.V.topRows(v0)).norm(), 1e-3);
}

TEST(Fem, vertices_outside_every_volume_follow_by_arap) {
  Fixture fx = box_fixture();
  // An antenna: a strip from inside the body (y = 0.1) to well outside it (y = 0.4).
  const int v0 = append(fx.shape.mesh, grid({-0.01, 0.1, 0.0}, {0.02, 0, 0}, {0, 0.3, 0}, 1, 12));
  fx.segmentation.face_segment.resize(static_cast<std::size_t>(fx.shape.mesh.F.rows()), 0);
  auto session = prepare(fx);
  const Eigen::Vector3d t(0.02, 0.03, -0.04);
  std::vector<SurfaceTarget> all;
  for (int p = 0; p < 6; ++p) all.push_back(translate(p, t));
  const DeformResult r = run(*session, {all});
  EXPECT_GT(r.outside_vertices, 0);
  for (Eigen::Index v = v0; v < r.V.rows(); ++v) {
    EXPECT_NEAR((r.V.row(v) - fx.shape.mesh.V.row(v) - t.transpose()).norm(), 0.0, 1e-4) << "antenna vertex " << v;
  }
}

TEST(Fem, same_result_for_any_thread_count) {
  Fixture fx = box_fixture();
  const Eigen::Vector3d lo(-0.2, -0.15, 0.15), hi(0.2, 0.15, 0.3);
  append(fx.shape.mesh, grid_box(lo, hi, 4));
  fx.names.push_back("roof");
  fx.segmentation.face_segment.resize(static_cast<std::size_t>(fx.shape.mesh.F.rows()), 1);
  fx.abstraction.segments.push_back(box_abstraction(1, "roof", lo, hi));
  SurfaceTarget roof = translate(kPlusZ, {0, 0, 0.05});
  roof.segment_index = 1;
  SurfaceTarget roof_anchor = anchor(kPlusZ + 1);
  roof_anchor.segment_index = 1;
  const DeformRequest request{{translate(kPlusY, {0, 0.05, 0}), anchor(kMinusY), roof, roof_anchor}};
  auto one = prepare(fx, nlohmann::json::object(), 1);
  auto two = prepare(fx, nlohmann::json::object(), 2);
  StageContext c2;
  c2.threads = 2;
  const DeformResult a = one->deform(request, StageContext{});
  const DeformResult b = two->deform(request, c2);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.tets, b.tets);
  EXPECT_EQ(a.salient_distortion, b.salient_distortion);
}

// A hood with a groove: a height field z(y) with a 45°-walled channel along x, inside a box
// abstraction. Stretching the box along y (across the groove) distorts the groove less with the
// vulnerability material than with the homogeneous one (YK14 Fig. 12).
TEST(Fem, vulnerability_material_distorts_salient_regions_less_than_homogeneous) {
  Fixture fx;
  fx.shape.id = "hood";
  const int nx = 20, ny = 60;
  const double h = 0.6 / ny;
  Mesh sheet = grid({-0.3, -0.3, 0.0}, {0.6, 0, 0}, {0, 0.6, 0}, nx, ny);
  for (Eigen::Index v = 0; v < sheet.V.rows(); ++v) {
    if (std::abs(sheet.V(v, 1) - 0.0) < 0.03 + 1e-9) sheet.V(v, 2) = -2.0 * h;
  }
  fx.shape.mesh = sheet;
  fx.names = {"body"};
  fx.segmentation.shape_id = "hood";
  fx.segmentation.face_segment.assign(static_cast<std::size_t>(sheet.F.rows()), 0);
  fx.abstraction.shape_id = "hood";
  fx.abstraction.segments.push_back(box_abstraction(0, "body", {-0.32, -0.32, -0.1}, {0.32, 0.32, 0.05}));
  const DeformRequest stretch{{translate(kPlusY, {0, 0.1, 0}), anchor(kMinusY)}};
  const nlohmann::json fine = {{"max_tet_volume", 0.0005}};
  nlohmann::json homogeneous = fine;
  homogeneous["material"] = "homogeneous";
  const DeformResult with_vulnerability = run(*prepare(fx, fine), stretch);
  const DeformResult with_homogeneous = run(*prepare(fx, homogeneous), stretch);
  RecordProperty("salient_distortion_vulnerability", std::to_string(with_vulnerability.salient_distortion));
  RecordProperty("salient_distortion_homogeneous", std::to_string(with_homogeneous.salient_distortion));
  EXPECT_GT(with_homogeneous.salient_distortion, 0.0);
  EXPECT_LT(with_vulnerability.salient_distortion, 0.8 * with_homogeneous.salient_distortion)
      << "vulnerability " << with_vulnerability.salient_distortion << ", homogeneous "
      << with_homogeneous.salient_distortion;
  EXPECT_EQ(with_vulnerability.inverted_tets, 0);
}

// Two housing boxes primitive-fit gave generated cars (seed 1; corners in box_mesh's order). Their
// faces are not axis-aligned, so each face's corners are coplanar only up to rounding, and
// TetGen's meshes of them have flat tetrahedra (normalised volume 0 to 1e-18) on their faces:
// exactly flat ones have NaN element stiffnesses, nearly flat ones entries of 1e15 (against
// about 1e-3) and negative eigenvalues. They are now left out of the meshes.
// Shape 'car-06', segment 'housing-back-right', density 1 (pipelines/demo.yaml's collection).
const std::array<Eigen::Vector3d, 8> kDemoCar06Housing = {
    Eigen::Vector3d(-0.12999219218762459, -0.086857659496138051, -0.33227726589382683),
    Eigen::Vector3d(-0.12791555033861907, -0.088922381805841805, -0.18422518883110672),
    Eigen::Vector3d(-0.12866324445289087, -0.012700929161110035, -0.33126172251180031),
    Eigen::Vector3d(-0.12658660260388532, -0.014765651470813788, -0.18320964544908017),
    Eigen::Vector3d(-0.18535333602269438, -0.085876365151719869, -0.33148706172551612),
    Eigen::Vector3d(-0.18327669417368883, -0.087941087461423623, -0.18343498466279595),
    Eigen::Vector3d(-0.18402438828796064, -0.011719634816691867, -0.33047151834348953),
    Eigen::Vector3d(-0.18194774643895512, -0.01378435712639562, -0.18241944128076942)};
// Shape 'car-00', segment 'housing-front-right', density 25 (the editor bench's collection).
const std::array<Eigen::Vector3d, 8> kDensity25Car00Housing = {
    Eigen::Vector3d(-0.1407384450657051, -0.050155580704037465, 0.19151385698006715),
    Eigen::Vector3d(-0.14172989964244051, -0.050541325506865832, 0.35405218244992864),
    Eigen::Vector3d(-0.14372141431767146, 0.031484869259483274, 0.19168941496415728),
    Eigen::Vector3d(-0.14471286889440688, 0.031099124456654907, 0.35422774043401878),
    Eigen::Vector3d(-0.19576176205067941, -0.052165284258001425, 0.19117345509643052),
    Eigen::Vector3d(-0.19675321662741482, -0.052551029060829792, 0.35371178056629204),
    Eigen::Vector3d(-0.19874473130264578, 0.029475165705519314, 0.19134901308052066),
    Eigen::Vector3d(-0.19973618587938119, 0.029089420902690948, 0.35388733855038212)};

// Checks a stretch of the box along its local axis `axis` by 0.01 (that face translated, the
// opposite one anchored): finite, exact at the handles, and no vertex farther than the handle
// (up to the extrapolation of the vertices just outside the volume).
void expect_sensible_stretch(const std::array<Eigen::Vector3d, 8>& corners, int axis, double offset) {
  const Fixture fx = parallelepiped_fixture(corners, 16, offset);
  auto session = prepare(fx);
  const Eigen::Vector3d direction = (corners[static_cast<std::size_t>(1 << axis)] - corners[0]).normalized();
  const DeformResult r = run(*session, {{translate(2 * axis, 0.01 * direction), anchor(2 * axis + 1)}});
  // The input still exercises the mechanism: TetGen's mesh had flat tetrahedra.
  EXPECT_NE(r.message.find("flat tetrahedra left out"), std::string::npos) << r.message;
  ASSERT_EQ(r.V.rows(), fx.shape.mesh.V.rows());
  ASSERT_TRUE(r.V.allFinite());
  EXPECT_EQ(r.outside_vertices, 0);
  EXPECT_EQ(r.inverted_tets, 0);
  EXPECT_LT(r.handle_residual, 1e-12);
  EXPECT_GT(r.volume_change, 0.0);
  EXPECT_LT(r.volume_change, 0.2);
  double largest = 0.0;
  for (Eigen::Index v = 0; v < r.V.rows(); ++v) largest = std::max(largest, (r.V.row(v) - fx.shape.mesh.V.row(v)).norm());
  EXPECT_GT(largest, 0.009);
  EXPECT_LT(largest, 0.0115);
}

// Before: the model vertices 0.0016 outside the +y face were embedded in flat tetrahedra with NaN
// barycentric coordinates, and the demo's co-deformation with fem returned non-finite vertices.
TEST(Fem, flat_tetrahedra_give_no_non_finite_vertices) {
  expect_sensible_stretch(kDemoCar06Housing, 1, 0.0016);
}

// Before: with the flat tetrahedra's vertices free, CHOLMOD found K_ff not positive definite (the
// editor bench's wheel edit at density 25 failed so on this housing).
TEST(Fem, flat_tetrahedra_leave_the_free_stiffness_block_positive_definite) {
  expect_sensible_stretch(kDensity25Car00Housing, 0, 0.0);
  expect_sensible_stretch(kDemoCar06Housing, 0, 0.0);
}

// A volume of two separate boxes, targets on one of them only: the other box's rigid motions
// would make the free stiffness block singular. That is an InputError naming the segment and the
// piece, not a failed factorisation.
TEST(Fem, a_separate_piece_of_a_volume_without_constraints_is_an_input_error) {
  Fixture fx = box_fixture();
  const Eigen::Vector3d lo(0.5, -0.2, -0.1), hi(0.8, 0.2, 0.1);
  append(fx.shape.mesh, grid_box(lo, hi, 4));
  fx.segmentation.face_segment.resize(static_cast<std::size_t>(fx.shape.mesh.F.rows()), 0);
  SegmentAbstraction& s = fx.abstraction.segments[0];
  const int f0 = static_cast<int>(s.volume.F.rows());
  append(s.volume, box_abstraction(0, "body", lo, hi).volume);
  s.surfaces.emplace_back();  // surface 6: the second box's faces
  s.surfaces.back().name = "body:other";
  s.surfaces.back().segment = 0;
  for (int f = f0; f < s.volume.F.rows(); ++f) s.surfaces.back().faces.push_back(f);
  auto session = prepare(fx);
  try {
    run(*session, {{translate(kPlusY, {0, 0.05, 0}), anchor(kMinusY)}});
    FAIL() << "a piece without constraints was solved";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'body'"), std::string::npos) << what;
    EXPECT_NE(what.find("separate pieces"), std::string::npos) << what;
  }
  // Anchoring the other box makes it solvable.
  const DeformResult r = run(*session, {{translate(kPlusY, {0, 0.05, 0}), anchor(kMinusY), anchor(6)}});
  EXPECT_TRUE(r.V.allFinite());
  EXPECT_LT(r.handle_residual, 1e-12);
}

TEST(Fem, overlapping_pieces_of_a_volume_are_meshed_apart_and_each_follows_its_constraints) {
  // A segment abstracted by a primitive per piece (primitive-fit's split_components): a lower box
  // and a cabin box that reaches into it. As one volume the two intersect; each piece is meshed on
  // its own.
  Fixture fx = box_fixture();
  const Eigen::Vector3d lo(-0.1, 0.1, -0.05), hi(0.1, 0.35, 0.05);
  append(fx.shape.mesh, grid_box(Eigen::Vector3d(-0.1, 0.2, -0.05), hi, 4));
  fx.segmentation.face_segment.resize(static_cast<std::size_t>(fx.shape.mesh.F.rows()), 0);
  SegmentAbstraction& s = fx.abstraction.segments[0];
  const SegmentAbstraction cabin = box_abstraction(0, "body#2", lo, hi);
  const int f0 = static_cast<int>(s.volume.F.rows());
  append(s.volume, cabin.volume);
  for (Surface surface : cabin.surfaces) {
    for (int& f : surface.faces) f += f0;
    s.surfaces.push_back(surface);
  }
  auto session = prepare(fx);
  const int cabin_top = 6 + kPlusY, cabin_bottom = 6 + kMinusY;
  const DeformResult r =
      run(*session, {{translate(cabin_top, {0, 0.05, 0}), anchor(cabin_bottom), anchor(kMinusY)}});
  ASSERT_TRUE(r.V.allFinite());
  EXPECT_LT(r.handle_residual, 1e-9);
  // The cabin's roof rises with its handle; the lower box's floor stays.
  for (Eigen::Index v = 0; v < fx.shape.mesh.V.rows(); ++v) {
    const Eigen::RowVector3d p = fx.shape.mesh.V.row(v);
    if (std::abs(p.y() - 0.35) < 1e-12) {
      EXPECT_NEAR(r.V(v, 1), 0.40, 1e-6) << "roof vertex " << v;
    }
    if (std::abs(p.y() + 0.2) < 1e-12) {
      EXPECT_NEAR((r.V.row(v) - p).norm(), 0.0, 1e-9) << "floor vertex " << v;
    }
  }
}
