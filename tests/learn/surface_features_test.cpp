#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/learn/seed_clusters.h"
#include "learn/abstraction_fixture.h"

namespace cohandle {
namespace {

using test::car_abstractions;
using test::surface_name;

struct Prepared {
  std::vector<Abstraction> abstractions;
  std::vector<SurfaceRef> surfaces;
  std::vector<int> seed;
  int seed_count = 0;
  Eigen::MatrixXd features;
};

Prepared prepare(std::vector<Abstraction> abstractions, int threads = 1) {
  Prepared p;
  p.abstractions = std::move(abstractions);
  p.surfaces = list_surfaces(p.abstractions);
  p.seed = seed_clusters(p.abstractions, p.surfaces, SeedOptions(), threads, &p.seed_count);
  p.features = surface_features(p.abstractions, p.surfaces, p.seed, p.seed_count, SeedOptions(), threads);
  return p;
}

const Surface& surface_of(const Prepared& p, std::size_t i) {
  const SurfaceRef& r = p.surfaces[i];
  return p.abstractions[static_cast<std::size_t>(r.shape)]
      .segments[static_cast<std::size_t>(r.segment)]
      .surfaces[static_cast<std::size_t>(r.surface)];
}

TEST(SurfaceFeatures, layout_is_e1_e2_e3_n_kappa) {
  const Prepared p = prepare(car_abstractions(4));
  ASSERT_EQ(p.features.rows(), static_cast<Eigen::Index>(p.surfaces.size()));
  ASSERT_EQ(p.features.cols(), 15);
  EXPECT_TRUE(p.features.allFinite());
  for (std::size_t i = 0; i < p.surfaces.size(); ++i) {
    const auto row = p.features.row(static_cast<Eigen::Index>(i));
    const Eigen::Vector3d e1 = row.segment<3>(0), e2 = row.segment<3>(3), e3 = row.segment<3>(6);
    EXPECT_TRUE(row.segment<3>(9).transpose().isApprox(surface_of(p, i).normal, 1e-12)) << i;
    EXPECT_NEAR(e1.dot(e2), 0.0, 1e-9);
    EXPECT_NEAR(e1.dot(e3), 0.0, 1e-9);
    EXPECT_NEAR(e2.dot(e3), 0.0, 1e-9);
    EXPECT_GE(e1.norm() + 1e-12, e2.norm());
    EXPECT_GE(e2.norm() + 1e-12, e3.norm());
  }
}

TEST(SurfaceFeatures, principal_vectors_measure_the_unscaled_surface_about_the_centre) {
  // The +z face of a body spanning 0.8 x 0.4 at z = 0.3: about the frame's centre its points
  // have root-mean-square extents 0.8 / sqrt(12) along x, 0.4 / sqrt(12) along y and 0.3 along z.
  std::vector<Abstraction> one(1);
  one[0].segments.push_back(test::box_segment(0, "body", Eigen::Vector3d(-0.4, -0.2, -0.3), Eigen::Vector3d(0.4, 0.2, 0.3)));
  const Prepared p = prepare(one);
  int plus_z = -1, minus_z = -1;
  for (std::size_t i = 0; i < p.surfaces.size(); ++i) {
    if (surface_name(p.abstractions, p.surfaces[i]) == "body:+z") plus_z = static_cast<int>(i);
    if (surface_name(p.abstractions, p.surfaces[i]) == "body:-z") minus_z = static_cast<int>(i);
  }
  ASSERT_GE(plus_z, 0);
  ASSERT_GE(minus_z, 0);
  const Eigen::RowVectorXd row = p.features.row(plus_z);
  EXPECT_TRUE(row.segment<3>(0).isApprox(Eigen::RowVector3d(0, 0, 0.3), 1e-9)) << row;
  EXPECT_TRUE(row.segment<3>(3).isApprox(Eigen::RowVector3d(0.8 / std::sqrt(12.0), 0, 0), 1e-9)) << row;
  EXPECT_TRUE(row.segment<3>(6).isApprox(Eigen::RowVector3d(0, 0.4 / std::sqrt(12.0), 0), 1e-9)) << row;
  // The axis along which the face lies off-centre points towards it, so the opposite face,
  // equal in size, differs in e1; the in-plane axes keep the largest-component-positive sign.
  const Eigen::RowVectorXd opposite = p.features.row(minus_z);
  EXPECT_TRUE(opposite.segment<3>(0).isApprox(Eigen::RowVector3d(0, 0, -0.3), 1e-9)) << opposite;
  EXPECT_TRUE(opposite.segment<6>(3).isApprox(row.segment<6>(3), 1e-9)) << opposite;
}

TEST(SurfaceFeatures, wheels_at_different_corners_have_different_features) {
  // Equal wheels of one shape differ only in position; the features must tell all four apart
  // (front/back and left/right). The curvature terms are left out: they are relative to a seed.
  const Prepared p = prepare(car_abstractions(3));
  std::map<std::string, std::vector<Eigen::RowVectorXd>> tread;
  for (std::size_t i = 0; i < p.surfaces.size(); ++i) {
    const std::string& name = surface_name(p.abstractions, p.surfaces[i]);
    if (name.rfind("wheel-", 0) == 0 && name.find(":radial") != std::string::npos) {
      tread[name].push_back(p.features.row(static_cast<Eigen::Index>(i)).head<12>());
    }
  }
  ASSERT_EQ(tread.size(), 4u);
  for (const auto& [a, fa] : tread) {
    for (const auto& [b, fb] : tread) {
      if (a < b) {
        EXPECT_GT((fa[0] - fb[0]).norm(), 0.1) << a << " vs " << b;
      }
    }
  }
}

TEST(SurfaceFeatures, curvature_terms_vanish_for_flat_and_single_surfaces) {
  const Prepared p = prepare(car_abstractions(4));
  bool radial_varies = false;
  for (std::size_t i = 0; i < p.surfaces.size(); ++i) {
    const std::string& name = surface_name(p.abstractions, p.surfaces[i]);
    const auto kappa = p.features.row(static_cast<Eigen::Index>(i)).segment<3>(12);
    // Planar surfaces all have the flat histogram: zero variance in their seed, κ = 0.
    if (name.find(":radial") == std::string::npos) EXPECT_EQ(kappa.norm(), 0.0) << name;
    else if (kappa.norm() > 1e-6) radial_varies = true;
  }
  // Wheels of different radii have different curvature histograms.
  EXPECT_TRUE(radial_varies);

  const Prepared single = prepare(car_abstractions(1));
  EXPECT_EQ(single.features.rightCols(3).norm(), 0.0);
}

TEST(SurfaceFeatures, same_result_for_any_thread_count) {
  const Prepared a = prepare(car_abstractions(4), 1);
  const Prepared b = prepare(car_abstractions(4), 3);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.features, b.features);
}

TEST(SurfaceFeatures, rejects_mismatched_seeds) {
  const auto abstractions = car_abstractions(2, 0);
  const auto surfaces = list_surfaces(abstractions);
  EXPECT_THROW(surface_features(abstractions, surfaces, {0}, 1, SeedOptions(), 1), InputError);
  std::vector<int> seed(surfaces.size(), 3);
  EXPECT_THROW(surface_features(abstractions, surfaces, seed, 2, SeedOptions(), 1), InputError);
}

TEST(PrepareClustering, packs_surfaces_seeds_and_features) {
  const auto abstractions = car_abstractions(3);
  const Collection collection = test::fixture_collection(abstractions);
  const Segmentation segmentation = test::fixture_segmentation(abstractions);
  const ClusteringInput input = prepare_clustering(collection, segmentation, abstractions, SeedOptions(), 2);
  EXPECT_EQ(input.collection, &collection);
  EXPECT_EQ(input.abstractions, &abstractions);
  EXPECT_EQ(input.surfaces.size(), 3u * 18u);
  EXPECT_EQ(input.seed.size(), input.surfaces.size());
  EXPECT_EQ(input.seed_count, 18);
  EXPECT_EQ(input.features.rows(), static_cast<Eigen::Index>(input.surfaces.size()));

  Collection fewer = collection;
  fewer.shapes.pop_back();
  EXPECT_THROW(prepare_clustering(fewer, segmentation, abstractions, SeedOptions(), 1), InputError);
}

}  // namespace
}  // namespace cohandle
