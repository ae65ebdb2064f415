// deform.contact_gap_change: the change of the distances between segments that touched before.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "cohandle/deform/contact_gap.h"
#include "cohandle/error.h"

using namespace cohandle;

namespace {

// Appends the closed surface of the box [lo, hi] as an n x n grid per side (sides not welded),
// labelled `segment`.
void add_box(Mesh& mesh, std::vector<int>& labels, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int n,
             int segment) {
  const Eigen::Vector3d e = hi - lo;
  const Eigen::Vector3d axes[3] = {{e(0), 0, 0}, {0, e(1), 0}, {0, 0, e(2)}};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d a = axes[(k + 1) % 3], b = axes[(k + 2) % 3];
    for (const Eigen::Vector3d& origin : {Eigen::Vector3d(lo), Eigen::Vector3d(lo + axes[k])}) {
      const int v0 = static_cast<int>(mesh.V.rows());
      mesh.V.conservativeResize(v0 + (n + 1) * (n + 1), 3);
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) mesh.V.row(v0 + i * (n + 1) + j) = (origin + a * i / n + b * j / n).transpose();
      const int f0 = static_cast<int>(mesh.F.rows());
      mesh.F.conservativeResize(f0 + 2 * n * n, 3);
      int f = f0;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const int p = v0 + i * (n + 1) + j, q = v0 + (i + 1) * (n + 1) + j;
          mesh.F.row(f++) << p, q, q + 1;
          mesh.F.row(f++) << p, q + 1, p + 1;
        }
      labels.insert(labels.end(), static_cast<std::size_t>(2 * n * n), segment);
    }
  }
}

// A body box and a roof box standing on its top face (y = 0.1), and a wheel box 0.1 away.
struct Scene {
  Mesh mesh;
  std::vector<int> labels;
  int roof_first = 0, roof_count = 0;
};

Scene scene() {
  Scene s;
  add_box(s.mesh, s.labels, {-0.3, -0.1, -0.2}, {0.3, 0.1, 0.2}, 6, 0);
  s.roof_first = static_cast<int>(s.mesh.V.rows());
  add_box(s.mesh, s.labels, {-0.1, 0.1, -0.1}, {0.1, 0.2, 0.1}, 4, 1);
  s.roof_count = static_cast<int>(s.mesh.V.rows()) - s.roof_first;
  add_box(s.mesh, s.labels, {0.4, -0.1, -0.1}, {0.5, 0.0, 0.1}, 2, 2);
  return s;
}

}  // namespace

TEST(ContactGap, an_unchanged_or_rigidly_moved_model_keeps_its_gaps) {
  const Scene s = scene();
  const ContactGapReport still = contact_gap_change(s.mesh, s.labels, s.mesh.V);
  ASSERT_EQ(still.pairs.size(), 1u);  // body-roof; the wheel touches nothing
  EXPECT_EQ(still.pairs[0].segment_a, 0);
  EXPECT_EQ(still.pairs[0].segment_b, 1);
  EXPECT_GT(still.pairs[0].samples, 10);
  EXPECT_NEAR(still.pairs[0].gap_before, 0.0, 1e-12);
  EXPECT_EQ(still.change, 0.0);
  MatrixX3d moved = s.mesh.V;
  moved.rowwise() += Eigen::RowVector3d(0.05, -0.02, 0.3);
  EXPECT_NEAR(contact_gap_change(s.mesh, s.labels, moved).change, 0.0, 1e-12);
}

TEST(ContactGap, a_part_lifted_off_its_neighbour_opens_the_gap_by_the_lift) {
  const Scene s = scene();
  MatrixX3d lifted = s.mesh.V;
  for (int v = s.roof_first; v < s.roof_first + s.roof_count; ++v) lifted(v, 1) += 0.03;
  const ContactGapReport r = contact_gap_change(s.mesh, s.labels, lifted);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_NEAR(r.change, 0.03, 1e-12);
  EXPECT_NEAR(r.pairs[0].gap_after, 0.03, 1e-12);
  // Sliding the roof along the body's top within the top keeps it touching.
  MatrixX3d slid = s.mesh.V;
  for (int v = s.roof_first; v < s.roof_first + s.roof_count; ++v) slid(v, 0) += 0.05;
  const ContactGapReport on = contact_gap_change(s.mesh, s.labels, slid);
  EXPECT_NEAR(on.change, 0.0, 1e-12);
  EXPECT_NEAR(on.pairs.at(0).change_a_to_b, 0.05, 1e-12);  // the body's top left uncovered
  // Slid 0.05 over the body's edge (x = 0.3): the overhang is 0.05 from the body.
  for (int v = s.roof_first; v < s.roof_first + s.roof_count; ++v) slid(v, 0) += 0.2;
  EXPECT_NEAR(contact_gap_change(s.mesh, s.labels, slid).change, 0.05, 1e-12);
}

TEST(ContactGap, near_contacts_within_the_tolerance_count) {
  Scene s;
  add_box(s.mesh, s.labels, {-0.3, -0.1, -0.2}, {0.3, 0.1, 0.2}, 4, 0);
  s.roof_first = static_cast<int>(s.mesh.V.rows());
  add_box(s.mesh, s.labels, {-0.1, 0.103, -0.1}, {0.1, 0.2, 0.1}, 2, 1);  // 0.003 above the body
  ContactGapOptions options;
  const ContactGapReport r = contact_gap_change(s.mesh, s.labels, s.mesh.V, options);
  ASSERT_EQ(r.pairs.size(), 1u);
  EXPECT_NEAR(r.pairs[0].gap_before, 0.003, 1e-12);
  options.tolerance = 0.002;
  EXPECT_TRUE(contact_gap_change(s.mesh, s.labels, s.mesh.V, options).pairs.empty());
  // Sampling: at most samples_per_side per side, still the same change for a uniform lift.
  options.tolerance = 0.005;
  options.samples_per_side = 3;
  MatrixX3d lifted = s.mesh.V;
  for (int v = s.roof_first; v < s.mesh.V.rows(); ++v) lifted(v, 1) += 0.01;
  const ContactGapReport sampled = contact_gap_change(s.mesh, s.labels, lifted, options);
  EXPECT_LE(sampled.pairs.at(0).samples, 6);
  EXPECT_NEAR(sampled.change, 0.01, 1e-12);
}

TEST(ContactGap, figures_name_the_segments) {
  const Scene s = scene();
  nlohmann::json figures;
  MatrixX3d lifted = s.mesh.V;
  for (int v = s.roof_first; v < s.roof_first + s.roof_count; ++v) lifted(v, 1) += 0.02;
  const double change = add_contact_gap_figures(s.mesh, s.labels, {"body", "roof", "wheel"}, lifted, figures);
  EXPECT_NEAR(change, 0.02, 1e-12);
  EXPECT_EQ(figures.at("contact_gap_change").get<double>(), change);
  ASSERT_EQ(figures.at("contact_pairs").size(), 1u);
  EXPECT_EQ(figures.at("contact_pairs")[0].at("a"), "body");
  EXPECT_EQ(figures.at("contact_pairs")[0].at("b"), "roof");
  EXPECT_THROW(add_contact_gap_figures(s.mesh, s.labels, {"body"}, lifted, figures), InputError);
}

TEST(ContactGap, bad_input_is_an_input_error) {
  const Scene s = scene();
  EXPECT_THROW(contact_gap_change(s.mesh, {0, 1}, s.mesh.V), InputError);
  EXPECT_THROW(contact_gap_change(s.mesh, s.labels, s.mesh.V.topRows(3)), InputError);
  MatrixX3d nan = s.mesh.V;
  nan(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(contact_gap_change(s.mesh, s.labels, nan), InputError);
  ContactGapOptions bad;
  bad.tolerance = 0.0;
  EXPECT_THROW(contact_gap_change(s.mesh, s.labels, s.mesh.V, bad), InputError);
}
