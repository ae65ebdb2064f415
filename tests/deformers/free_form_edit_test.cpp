// Free-form handle edits through every deformer: a box body's top silhouette, seen from the side,
// bent into an arch (cohandle/deform/silhouette.h gives the volume-vertex targets); and the
// contact-gap figure of the influence deformer's external constraints.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cohandle/deform/contact_gap.h"
#include "cohandle/deform/silhouette.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/deformer.h"
#include "support/plugin_stages.h"

using namespace cohandle;

namespace {

// Box surfaces in the order +x, -x, +y, -y, +z, -z, each an n x n grid of quads.
constexpr int kTop = 2, kBottom = 3;

// The closed, welded surface of the box [lo, hi], each side an outward n x n grid; `side` gets
// each face's side (0..5).
Mesh welded_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n, std::vector<int>* side = nullptr) {
  const Eigen::Vector3d e = hi - lo;
  const Eigen::Vector3d x(e(0), 0, 0), y(0, e(1), 0), z(0, 0, e(2));
  // origin, u, w per side so that u x w points outward.
  const std::array<std::array<Eigen::Vector3d, 3>, 6> sides = {{{lo + x, y, z}, {lo, z, y}, {lo + y, z, x},
                                                               {lo, x, z}, {lo + z, x, y}, {lo, y, x}}};
  std::map<std::tuple<long, long, long>, int> index;
  std::vector<Eigen::Vector3d> V;
  std::vector<Eigen::Vector3i> F;
  auto vertex = [&](const Eigen::Vector3d& p) {
    const auto key = std::make_tuple(std::lround(p(0) * 1e9), std::lround(p(1) * 1e9), std::lround(p(2) * 1e9));
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    V.push_back(p);
    return index[key] = static_cast<int>(V.size()) - 1;
  };
  for (int s = 0; s < 6; ++s) {
    const auto& [origin, u, w] = sides[static_cast<std::size_t>(s)];
    auto at = [&](int i, int j) { return vertex(origin + u * i / n + w * j / n); };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        F.emplace_back(at(i, j), at(i + 1, j), at(i + 1, j + 1));
        F.emplace_back(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        if (side) side->insert(side->end(), 2, s);
      }
  }
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(V.size()), 3);
  for (std::size_t i = 0; i < V.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = V[i].transpose();
  m.F.resize(static_cast<Eigen::Index>(F.size()), 3);
  for (std::size_t i = 0; i < F.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) = F[i].transpose();
  return m;
}

// One segment: the box as its original mesh (fine grid) and as its abstraction volume (coarser
// grid), six plane surfaces.
SegmentAbstraction box_segment(int segment, const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                               int n) {
  SegmentAbstraction s;
  s.segment = segment;
  std::vector<int> side;
  s.volume = welded_box(lo, hi, n, &side);
  s.coverage = 1.0;
  const char* tags[6] = {"+x", "-x", "+y", "-y", "+z", "-z"};
  s.surfaces.resize(6);
  for (int p = 0; p < 6; ++p) {
    Surface& surface = s.surfaces[static_cast<std::size_t>(p)];
    surface.name = name + ":" + tags[p];
    surface.segment = segment;
    surface.family = SurfaceFamily::Plane;
    surface.primitive = "box";
  }
  for (std::size_t f = 0; f < side.size(); ++f) s.surfaces[static_cast<std::size_t>(side[f])].faces.push_back(static_cast<int>(f));
  return s;
}

struct Scene {
  Shape shape;
  ShapeSegmentation segmentation;
  std::vector<std::string> names;
  Abstraction abstraction;
};

void add_box(Scene& scene, const std::string& name, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int original_n,
             int volume_n) {
  const int segment = static_cast<int>(scene.names.size());
  scene.names.push_back(name);
  const Mesh part = welded_box(lo, hi, original_n);
  Mesh& mesh = scene.shape.mesh;
  const Eigen::Index v0 = mesh.V.rows(), f0 = mesh.F.rows();
  mesh.V.conservativeResize(v0 + part.V.rows(), 3);
  mesh.V.bottomRows(part.V.rows()) = part.V;
  mesh.F.conservativeResize(f0 + part.F.rows(), 3);
  mesh.F.bottomRows(part.F.rows()) = (part.F.array() + static_cast<int>(v0)).matrix();
  scene.segmentation.face_segment.insert(scene.segmentation.face_segment.end(), static_cast<std::size_t>(part.F.rows()),
                                         segment);
  scene.abstraction.segments.push_back(box_segment(segment, name, lo, hi, volume_n));
}

Scene body_scene() {
  Scene s;
  s.shape.id = s.segmentation.shape_id = s.abstraction.shape_id = "box";
  add_box(s, "body", {-0.1, -0.1, -0.3}, {0.1, 0.1, 0.3}, 16, 8);
  return s;
}

double arch(double t) { return 4.0 * t * (1.0 - t); }

std::unique_ptr<DeformSession> prepare(const std::string& plugin, const Scene& s, const nlohmann::json& params = {}) {
  auto deformer = test::make_stage<Deformer>(test::build_plugin_host(), StageKind::Deform, plugin,
                                             params.is_null() ? nlohmann::json::object() : params);
  StageContext context;
  context.threads = 1;
  return deformer->prepare(s.shape, s.segmentation, s.names, s.abstraction, context);
}

SurfaceTarget target(int segment, int surface, HandleRole role,
                     const Eigen::Affine3d& transform = Eigen::Affine3d::Identity()) {
  SurfaceTarget t;
  t.segment_index = segment;
  t.surface = surface;
  t.role = role;
  t.transform = transform;
  return t;
}

}  // namespace

class FreeFormEdit : public ::testing::TestWithParam<std::string> {};

// The top's side-view outline (u = z, v = y) drawn as an arch 0.05 high in handle space; the
// bottom anchored. The deformed original mesh's top follows the arch within 2e-3 (the volume's
// grid step is 0.075 along z: piecewise-linear interpolation of the arch between its vertices is
// off by at most 0.075² / 8 · 8 · 0.05 / 0.6² ≈ 8e-4).
TEST_P(FreeFormEdit, a_box_top_bent_into_an_arch_follows_it) {
  const Scene s = body_scene();
  Silhouette silhouette;
  silhouette.view = "side";
  silhouette.space = "handle";
  for (int k = 0; k <= 40; ++k) {
    const double t = k / 40.0;
    silhouette.points.push_back({t, 0.05 / 0.6 * arch(t)});
  }
  const SegmentAbstraction& body = s.abstraction.segments[0];
  SurfaceTarget top = target(0, kTop, HandleRole::UserEdited);
  top.vertex_targets = apply_silhouette(body.volume.F, body.surfaces[kTop].faces, body.volume.V, silhouette);
  DeformRequest request;
  request.targets = {top, target(0, kBottom, HandleRole::Anchored)};
  auto session = prepare(GetParam(), s);
  const DeformResult out = session->deform(request, StageContext{});
  ASSERT_EQ(out.V.rows(), s.shape.mesh.V.rows());
  double worst = 0.0, middle = 0.0, bottom = 0.0;
  int checked = 0;
  for (Eigen::Index v = 0; v < s.shape.mesh.V.rows(); ++v) {
    const Eigen::RowVector3d p = s.shape.mesh.V.row(v);
    if (std::abs(p.y() + 0.1) < 1e-12) bottom = std::max(bottom, (out.V.row(v) - p).norm());
    // The top's vertices off its edges (an edge vertex may belong to a side surface).
    if (std::abs(p.y() - 0.1) > 1e-12 || std::abs(p.x()) > 0.09 || std::abs(p.z()) > 0.29) continue;
    const double t = (out.V(v, 2) + 0.3) / 0.6;
    worst = std::max(worst, std::abs(out.V(v, 1) - (0.1 + 0.05 * arch(t))));
    if (std::abs(p.z()) < 1e-12) middle = std::max(middle, out.V(v, 1) - 0.1);
    ++checked;
  }
  EXPECT_GT(checked, 100);
  EXPECT_LT(worst, 2e-3) << GetParam();
  EXPECT_NEAR(middle, 0.05, 2e-3) << GetParam();
  EXPECT_LT(bottom, 1e-9) << GetParam();  // anchored
  std::printf("%s: largest distance of the top from the arch %.2e, middle raised by %.4f\n", GetParam().c_str(), worst,
              middle);
}

INSTANTIATE_TEST_SUITE_P(Deformers, FreeFormEdit, ::testing::Values("fem", "arap", "influence"));

// A roof box standing on the body's top: lifting the body's top by 0.02 (bottom anchored) with the
// influence deformer. With external constraints the roof's vertices on the body move with it and
// the contact gap stays ~0 (near = 5, far = 10: k = 1 in the whole region, so the roof's
// vertices follow the top exactly); with the default k (< 1 away from the handle's centre) they
// follow most of the way; without external constraints the roof stays and the gap opens by the
// lift.
TEST(ContactGapDeform, influence_external_constraints_keep_parts_together) {
  Scene s = body_scene();
  add_box(s, "roof", {-0.05, 0.1, -0.1}, {0.05, 0.15, 0.1}, 4, 2);
  DeformRequest request;
  request.targets = {target(0, kTop, HandleRole::UserEdited, Eigen::Affine3d(Eigen::Translation3d(0, 0.02, 0))),
                     target(0, kBottom, HandleRole::Anchored)};
  auto gap = [&](const nlohmann::json& params) {
    const DeformResult out = prepare("influence", s, params)->deform(request, StageContext{});
    const ContactGapReport r = contact_gap_change(s.shape.mesh, s.segmentation.face_segment, out.V);
    EXPECT_EQ(r.pairs.size(), 1u);
    return r.change;
  };
  const double exact = gap({{"near", 5.0}, {"far", 10.0}});
  const double default_k = gap(nlohmann::json::object());
  const double without = gap({{"external_constraints", false}});
  std::printf("contact gap change: k = 1 %.2e, default k %.2e, no external constraints %.2e\n", exact, default_k,
              without);
  EXPECT_LT(exact, 1e-9);
  EXPECT_NEAR(without, 0.02, 1e-9);
  EXPECT_LT(default_k, 0.5 * without);
}
