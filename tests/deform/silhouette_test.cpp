// Free-form handle edits: a polyline in an orthographic view as the targets of a surface's
// volume vertices (cohandle/deform/silhouette.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>

#include "cohandle/deform/silhouette.h"
#include "cohandle/error.h"

using namespace cohandle;

namespace {

// An (n + 1) x (n + 1) grid over the rectangle origin + s·a + t·b, s, t in [0, 1].
Mesh grid(const Eigen::Vector3d& origin, const Eigen::Vector3d& a, const Eigen::Vector3d& b, int n) {
  Mesh m;
  m.V.resize((n + 1) * (n + 1), 3);
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) m.V.row(i * (n + 1) + j) = (origin + a * i / n + b * j / n).transpose();
  m.F.resize(2 * n * n, 3);
  int f = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const int p = i * (n + 1) + j, q = (i + 1) * (n + 1) + j;
      m.F.row(f++) << p, q, q + 1;
      m.F.row(f++) << p, q + 1, p + 1;
    }
  return m;
}

std::vector<int> all_faces(const Mesh& m) {
  std::vector<int> faces;
  for (int f = 0; f < m.F.rows(); ++f) faces.push_back(f);
  return faces;
}

// A flat top face y = 0.1 over x in [-0.1, 0.1], z in [-0.3, 0.3] (the side view's u is z).
Mesh top_face(int n = 8) { return grid({-0.1, 0.1, -0.3}, {0, 0, 0.6}, {0.2, 0, 0}, n); }

double arch(double t) { return 4.0 * t * (1.0 - t); }

Silhouette arch_silhouette(double height_fraction, int samples) {
  Silhouette s;
  s.view = "side";
  s.space = "handle";
  for (int k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) / samples;
    s.points.push_back({t, height_fraction * arch(t)});
  }
  return s;
}

std::map<int, Eigen::Vector3d> targets(const Mesh& m, const Silhouette& s) {
  std::map<int, Eigen::Vector3d> out;
  for (const auto& [v, p] : apply_silhouette(m.F, all_faces(m), m.V, s)) out[v] = p;
  return out;
}

}  // namespace

TEST(Silhouette, view_axes) {
  EXPECT_EQ(silhouette_axes("side").u, 2);
  EXPECT_EQ(silhouette_axes("side").v, 1);
  EXPECT_EQ(silhouette_axes("top").u, 2);
  EXPECT_EQ(silhouette_axes("top").v, 0);
  EXPECT_EQ(silhouette_axes("front").u, 0);
  EXPECT_EQ(silhouette_axes("front").v, 1);
  EXPECT_THROW(silhouette_axes("back"), InputError);
}

TEST(Silhouette, a_flat_top_bent_into_an_arch_in_handle_space) {
  const Mesh m = top_face(8);
  // Polyline nodes at every grid column: the vertices land exactly on the arch (height 0.05 =
  // 0.05 / 0.6 of the length).
  const auto out = targets(m, arch_silhouette(0.05 / 0.6, 8));
  ASSERT_EQ(out.size(), static_cast<std::size_t>(m.V.rows()));
  for (const auto& [v, p] : out) {
    const double t = (m.V(v, 2) + 0.3) / 0.6;
    EXPECT_NEAR(p.y(), 0.1 + 0.05 * arch(t), 1e-12);
    EXPECT_EQ(p.x(), m.V(v, 0));  // only v moves
    EXPECT_EQ(p.z(), m.V(v, 2));
  }
}

TEST(Silhouette, between_polyline_points_the_offset_is_interpolated) {
  const Mesh m = top_face(8);
  Silhouette s;
  s.points = {{0.0, 0.0}, {0.5, 0.1}, {1.0, 0.0}};  // a tent, 0.1 of the length high
  const auto out = targets(m, s);
  for (const auto& [v, p] : out) {
    const double t = (m.V(v, 2) + 0.3) / 0.6;
    EXPECT_NEAR(p.y(), 0.1 + 0.6 * 0.1 * (t <= 0.5 ? t / 0.5 : (1.0 - t) / 0.5), 1e-12);
  }
}

TEST(Silhouette, model_space_points_are_the_outline_and_the_ends_extend) {
  const Mesh m = top_face(8);
  Silhouette s;
  s.space = "model";
  s.points = {{-0.15, 0.1}, {0.15, 0.2}};  // over the middle half only: 0.1 up to 0.2
  const auto out = targets(m, s);
  for (const auto& [v, p] : out) {
    const double z = m.V(v, 2);
    const double expected = z <= -0.15 ? 0.1 : z >= 0.15 ? 0.2 : 0.1 + (z + 0.15) / 0.3 * 0.1;
    EXPECT_NEAR(p.y(), expected, 1e-12) << "z " << z;
  }
}

TEST(Silhouette, the_far_side_stays_or_follows) {
  // A side wall x = 0.1 spanning y in [-0.1, 0.1]: from the side it is a rectangle whose upper
  // boundary is y = 0.1.
  const Mesh wall = grid({0.1, -0.1, -0.3}, {0, 0, 0.6}, {0, 0.2, 0}, 4);
  Silhouette s;
  s.points = {{0.0, 0.1}, {1.0, 0.1}};  // raise the outline by 0.06 everywhere
  for (const std::string far : {"stay", "follow"}) {
    s.far_side = far;
    for (const auto& [v, p] : targets(wall, s)) {
      const double fraction = far == "follow" ? 1.0 : (wall.V(v, 1) + 0.1) / 0.2;
      EXPECT_NEAR(p.y() - wall.V(v, 1), 0.06 * fraction, 1e-12) << far;
    }
  }
  // The lower outline moves the bottom and keeps the top.
  s.far_side = "stay";
  s.outline = "lower";
  s.points = {{0.0, -0.1}, {1.0, -0.1}};  // handle space: the lower boundary down by 0.06
  for (const auto& [v, p] : targets(wall, s)) {
    const double fraction = (0.1 - wall.V(v, 1)) / 0.2;
    EXPECT_NEAR(p.y() - wall.V(v, 1), -0.06 * fraction, 1e-12);
  }
}

TEST(Silhouette, the_top_view_moves_along_x) {
  const Mesh m = top_face(4);
  Silhouette s;
  s.view = "top";  // (u, v) = (z, x): the upper outline is x = 0.1
  s.space = "model";
  s.points = {{-0.3, 0.15}, {0.3, 0.15}};
  for (const auto& [v, p] : targets(m, s)) {
    const double fraction = (m.V(v, 0) + 0.1) / 0.2;
    EXPECT_NEAR(p.x() - m.V(v, 0), 0.05 * fraction, 1e-12);
    EXPECT_EQ(p.y(), m.V(v, 1));
  }
}

TEST(Silhouette, bad_input_is_an_input_error) {
  const Mesh m = top_face(2);
  auto fails = [&](const Silhouette& s, const std::string& words) {
    try {
      apply_silhouette(m.F, all_faces(m), m.V, s);
      ADD_FAILURE() << "no error for " << words;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  Silhouette one;
  one.points = {{0.0, 0.0}};
  fails(one, "at least 2 points");
  Silhouette nan;
  nan.points = {{0.0, 0.0}, {1.0, std::numeric_limits<double>::quiet_NaN()}};
  fails(nan, "not finite");
  Silhouette back;
  back.points = {{0.0, 0.0}, {0.6, 0.0}, {0.4, 0.1}};
  fails(back, "increase strictly");
  Silhouette view;
  view.view = "rear";
  view.points = {{0.0, 0.0}, {1.0, 0.0}};
  fails(view, "unknown view");
  Silhouette space = view;
  space.view = "side";
  space.space = "screen";
  fails(space, "unknown space");
  // A face in the plane z = 0.3 seen from the side (u = z) has no extent along u.
  const Mesh end = grid({-0.1, -0.1, 0.3}, {0.2, 0, 0}, {0, 0.2, 0}, 2);
  Silhouette ok;
  ok.points = {{0.0, 0.0}, {1.0, 0.1}};
  try {
    apply_silhouette(end.F, all_faces(end), end.V, ok);
    ADD_FAILURE() << "no error for an edge-on surface";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no extent along z in the side view"), std::string::npos) << e.what();
  }
  EXPECT_THROW(apply_silhouette(m.F, {}, m.V, ok), InputError);
}
