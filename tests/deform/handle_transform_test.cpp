#include "cohandle/deform/handle_transform.h"

#include <cmath>

#include <gtest/gtest.h>

#include "cohandle/error.h"

using namespace cohandle;

namespace {

Surface plane_surface(const Eigen::Vector3d& centroid) {
  Surface s;
  s.name = "body:+z";
  s.family = SurfaceFamily::Plane;
  s.parameters = {0, 0, 1, centroid.z()};
  s.centroid = centroid;
  return s;
}

Surface cylinder_surface(const Eigen::Vector3d& centre, const Eigen::Vector3d& axis, double r, double l) {
  Surface s;
  s.name = "wheel:radial";
  s.family = SurfaceFamily::Cylinder;
  s.parameters = {centre.x(), centre.y(), centre.z(), axis.x(), axis.y(), axis.z(), r, l};
  s.centroid = centre;
  return s;
}

void expect_near(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double tol = 1e-12) {
  EXPECT_NEAR((a - b).norm(), 0.0, tol) << a.transpose() << " vs " << b.transpose();
}

}  // namespace

TEST(HandleTransform, unchanged_values_give_the_identity) {
  const Surface s = plane_surface({0.1, 0.2, 0.3});
  const std::map<Dof, double> v{{Dof::Tx, 0.1}, {Dof::Ty, 0.2}, {Dof::Tz, 0.3}, {Dof::Sx, 0.4}, {Dof::Rz, 10.0}};
  const Eigen::Affine3d T = handle_transform(s, v, v, 1.0);
  EXPECT_TRUE(T.matrix().isApprox(Eigen::Matrix4d::Identity(), 1e-14));
}

TEST(HandleTransform, translation_is_divided_by_the_shape_scale) {
  const Surface s = plane_surface({0.05, 0.0, 0.15});
  // Statistics frame = normalised frame x 2: t = 2 x centroid.
  const std::map<Dof, double> before{{Dof::Tx, 0.1}, {Dof::Ty, 0.0}, {Dof::Tz, 0.3}};
  std::map<Dof, double> after = before;
  after[Dof::Tx] = 0.3;
  const Eigen::Affine3d T = handle_transform(s, before, after, 2.0);
  expect_near(T * Eigen::Vector3d(0.05, 0.0, 0.15), Eigen::Vector3d(0.15, 0.0, 0.15));
  expect_near(T * Eigen::Vector3d(0.0, 0.1, 0.0), Eigen::Vector3d(0.1, 0.1, 0.0));
}

TEST(HandleTransform, spans_scale_about_the_surface_and_an_axis_without_extent_stays) {
  const Surface s = plane_surface({0.0, 0.0, 0.2});
  const std::map<Dof, double> before{{Dof::Tx, 0.0}, {Dof::Ty, 0.0}, {Dof::Tz, 0.2},
                                     {Dof::Sx, 0.4}, {Dof::Sy, 0.2}, {Dof::Sz, 0.0}};
  std::map<Dof, double> after = before;
  after[Dof::Sx] = 0.6;
  after[Dof::Sz] = 0.1;  // a plane's normal extent cannot be scaled from zero
  const Eigen::Affine3d T = handle_transform(s, before, after, 1.0);
  expect_near(T * Eigen::Vector3d(0.2, 0.1, 0.2), Eigen::Vector3d(0.3, 0.1, 0.2));
  expect_near(T * Eigen::Vector3d(-0.2, -0.1, 0.2), Eigen::Vector3d(-0.3, -0.1, 0.2));
}

TEST(HandleTransform, cylinder_radius_and_length_scale_across_and_along_the_axis) {
  const Surface s = cylinder_surface({0.3, -0.1, 0.25}, {1, 0, 0}, 0.08, 0.05);
  const std::map<Dof, double> before{{Dof::Tx, 0.3}, {Dof::Ty, -0.1}, {Dof::Tz, 0.25}, {Dof::R, 0.08}, {Dof::L, 0.05}};
  std::map<Dof, double> after = before;
  after[Dof::R] = 0.1;    // +25 %
  after[Dof::L] = 0.025;  // -50 %
  const Eigen::Affine3d T = handle_transform(s, before, after, 1.0);
  // A point on the rim at the cap: radius 0.08 -> 0.1, axial offset 0.025 -> 0.0125.
  expect_near(T * Eigen::Vector3d(0.325, -0.1, 0.33), Eigen::Vector3d(0.3125, -0.1, 0.35));
  expect_near(T * Eigen::Vector3d(0.3, -0.1, 0.25), Eigen::Vector3d(0.3, -0.1, 0.25));
}

TEST(HandleTransform, rotation_turns_about_the_surface_centre) {
  const Surface s = plane_surface({1.0, 0.0, 0.0});
  const std::map<Dof, double> before{{Dof::Tx, 1.0}, {Dof::Ty, 0.0}, {Dof::Tz, 0.0}, {Dof::Rz, 0.0}};
  std::map<Dof, double> after = before;
  after[Dof::Rz] = 90.0;
  const Eigen::Affine3d T = handle_transform(s, before, after, 1.0);
  expect_near(T * Eigen::Vector3d(2.0, 0.0, 0.0), Eigen::Vector3d(1.0, 1.0, 0.0), 1e-12);
  expect_near(T * Eigen::Vector3d(1.0, 0.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0), 1e-12);
  // An angle defined on one side only does not rotate.
  const std::map<Dof, double> no_angle{{Dof::Tx, 1.0}, {Dof::Ty, 0.0}, {Dof::Tz, 0.0}};
  EXPECT_TRUE(handle_transform(s, no_angle, after, 1.0).linear().isApprox(Eigen::Matrix3d::Identity()));
}

TEST(HandleTransform, bad_values_are_refused) {
  const Surface s = cylinder_surface({0, 0, 0}, {0, 1, 0}, 0.1, 0.1);
  const std::map<Dof, double> before{{Dof::R, 0.1}};
  EXPECT_THROW(handle_transform(s, before, before, 0.0), InputError);
  EXPECT_THROW(handle_transform(s, before, before, std::nan("")), InputError);
  EXPECT_THROW(handle_transform(s, before, {{Dof::R, -0.1}}, 1.0), InputError);
  EXPECT_THROW(handle_transform(s, before, {{Dof::R, std::nan("")}}, 1.0), InputError);
}

// deform_request: instances of moved handles become surface targets; anchors are held.
#include "cohandle/deform/deform_request.h"

namespace {

HandleModel two_handle_model() {
  HandleModel m;
  m.shape_scale = {1.0, 2.0};
  for (int h = 0; h < 2; ++h) {
    Handle handle;
    handle.name = h == 0 ? "body:+z" : "body:-z";
    for (int shape = 0; shape < 2; ++shape) {
      HandleInstance inst;
      inst.shape = shape;
      inst.segment = 0;
      inst.surface = h;
      const double z = (h == 0 ? 0.2 : -0.2) * m.shape_scale[static_cast<std::size_t>(shape)];
      inst.values = {{Dof::Tx, 0.0}, {Dof::Ty, 0.0}, {Dof::Tz, z}, {Dof::Sx, 0.4 * m.shape_scale[static_cast<std::size_t>(shape)]}};
      handle.instances.push_back(inst);
    }
    m.handles.push_back(handle);
  }
  return m;
}

Abstraction two_face_abstraction() {
  Abstraction a;
  a.shape_id = "car-1";
  SegmentAbstraction seg;
  seg.segment = 0;
  seg.surfaces = {plane_surface({0, 0, 0.2}), plane_surface({0, 0, -0.2})};
  a.segments.push_back(seg);
  return a;
}

}  // namespace

TEST(DeformRequest, moved_handles_become_targets_and_anchors_are_held) {
  const HandleModel m = two_handle_model();
  // Shape 1 is twice the mean size: its statistics-frame values are twice its normalised ones.
  HandleMotion lift{0, HandleRole::UserEdited, {{Dof::Tz, 0.4}, {Dof::Sx, 0.8}}, {{Dof::Tz, 0.6}, {Dof::Sx, 1.2}}, {}};
  HandleMotion hold{1, HandleRole::Anchored, {}, {}, {}};
  const DeformRequest r = deform_request(m, 1, two_face_abstraction(), {lift, hold});
  ASSERT_EQ(r.targets.size(), 2u);
  EXPECT_EQ(r.targets[0].surface, 0);
  EXPECT_EQ(r.targets[0].role, HandleRole::UserEdited);
  // +0.2 in the statistics frame is +0.1 in the shape's frame; sx grows by half about the centre.
  expect_near(r.targets[0].transform * Eigen::Vector3d(0.2, 0.0, 0.2), Eigen::Vector3d(0.3, 0.0, 0.3));
  EXPECT_EQ(r.targets[1].role, HandleRole::Anchored);
  EXPECT_TRUE(r.targets[1].transform.matrix().isApprox(Eigen::Matrix4d::Identity()));
  // An anchor that keeps its place but follows a size: scaled about its own centre.
  HandleMotion grow{1, HandleRole::Anchored, {{Dof::Sx, 0.8}}, {{Dof::Sx, 1.6}}, {}};
  const DeformRequest g = deform_request(m, 1, two_face_abstraction(), {grow});
  ASSERT_EQ(g.targets.size(), 1u);
  expect_near(g.targets[0].transform * Eigen::Vector3d(0.2, 0.0, -0.2), Eigen::Vector3d(0.4, 0.0, -0.2));
  const DeformRequest u = deform_request(m, 1, two_face_abstraction(), {HandleMotion{1, HandleRole::Untouched, {{Dof::Sx, 0.8}}, {{Dof::Sx, 1.6}}, {}}});
  EXPECT_TRUE(u.targets[0].transform.matrix().isApprox(Eigen::Matrix4d::Identity()));
}

TEST(DeformRequest, bad_references_are_refused) {
  const HandleModel m = two_handle_model();
  EXPECT_THROW(deform_request(m, 5, two_face_abstraction(), {}), InputError);
  EXPECT_THROW(deform_request(m, 0, two_face_abstraction(), {HandleMotion{7, HandleRole::UserEdited, {}, {}, {}}}), InputError);
  Abstraction missing = two_face_abstraction();
  missing.segments[0].surfaces.pop_back();
  EXPECT_THROW(deform_request(m, 0, missing, {HandleMotion{1, HandleRole::UserEdited, {}, {}, {}}}), InputError);
}

TEST(DeformRequest, a_silhouette_becomes_targets_of_the_surface_volume_vertices) {
  const HandleModel m = two_handle_model();
  Abstraction a = two_face_abstraction();
  // The +z surface is the square z = 0.2, x and y in [-0.2, 0.2], of a volume that also has a
  // vertex off it.
  Mesh& volume = a.segments[0].volume;
  volume.V.resize(5, 3);
  volume.V << -0.2, -0.2, 0.2, 0.2, -0.2, 0.2, 0.2, 0.2, 0.2, -0.2, 0.2, 0.2, 0.0, 0.0, -0.2;
  volume.F.resize(2, 3);
  volume.F << 0, 1, 2, 0, 2, 3;
  a.segments[0].surfaces[0].faces = {0, 1};
  Silhouette s;
  s.view = "front";  // (u, v) = (x, y): the upper outline y = 0.2 goes to 0.3
  s.space = "model";
  s.points = {{-0.2, 0.3}, {0.2, 0.3}};
  // Lifted by tz first (+0.1 in the shape's frame), then reshaped.
  HandleMotion lift{0, HandleRole::UserEdited, {{Dof::Tz, 0.4}}, {{Dof::Tz, 0.6}}, {s}};
  const DeformRequest r = deform_request(m, 1, a, {lift});
  ASSERT_EQ(r.targets.size(), 1u);
  ASSERT_EQ(r.targets[0].vertex_targets.size(), 4u);  // the surface's vertices only
  for (const auto& [v, p] : r.targets[0].vertex_targets) {
    const Eigen::Vector3d x = volume.V.row(v).transpose();
    const double raise = 0.1 * (x.y() + 0.2) / 0.4;  // the lower edge stays (far_side: stay)
    expect_near(p, Eigen::Vector3d(x.x(), x.y() + raise, x.z() + 0.1));
  }
  // Seen from the side the square is edge-on: an error naming the handle.
  lift.silhouettes[0].view = "side";
  try {
    deform_request(m, 1, a, {lift});
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("handle 'body:+z'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no extent along z"), std::string::npos) << e.what();
  }
}
