// The scale-out shortcuts give the same clusterings as measuring every pair: the seed bounds
// (SeedOptions::bounds) and the k-d tree of mean shift (MeanShiftOptions::spatial_index), on
// generated cars abstracted by primitive-fit and on the learn fixtures.
#include <vector>

#include <gtest/gtest.h>

#include "cohandle/cluster/constrained_mean_shift.h"
#include "cohandle/core/parallel.h"
#include "cohandle/generate/generator.h"
#include "cohandle/learn/seed_clusters.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/segmenter.h"
#include "cluster/blobs.h"
#include "learn/abstraction_fixture.h"
#include "support/plugin_stages.h"

namespace cohandle {
namespace {

struct Generated {
  Collection collection;
  Segmentation segmentation;
  std::vector<Abstraction> abstractions;
};

// `count` generated cars, segmented by their labels and abstracted by primitive-fit.
Generated generated_cars(int count, unsigned long long seed) {
  PluginHost& host = test::build_plugin_host();
  GenerateOptions g;
  g.count = count;
  g.seed = seed;
  g.threads = 2;
  Generated out;
  out.collection = generate_collection(g);
  StageContext context;
  context.threads = 2;
  out.segmentation = test::make_stage<Segmenter>(host, StageKind::Segment, "given-labels")->segment(out.collection, context);
  auto abstractor = test::make_stage<Abstractor>(host, StageKind::Abstract, "primitive-fit");
  context.threads = 1;
  out.abstractions.resize(out.collection.shapes.size());
  parallel_for(out.collection.shapes.size(), 2, [&](std::size_t i) {
    out.abstractions[i] = abstractor->abstract(out.collection.shapes[i], out.segmentation.shapes[i],
                                               out.segmentation.segment_names, context);
  });
  return out;
}

const Generated& cars() {
  static const Generated g = generated_cars(10, 3);
  return g;
}

void expect_same_seeds(const std::vector<Abstraction>& abstractions, SeedOptions options) {
  const auto surfaces = list_surfaces(abstractions);
  int bounded_count = 0, full_count = 0;
  options.bounds = true;
  const std::vector<int> bounded = seed_clusters(abstractions, surfaces, options, 2, &bounded_count);
  options.bounds = false;
  const std::vector<int> full = seed_clusters(abstractions, surfaces, options, 2, &full_count);
  EXPECT_EQ(bounded, full);
  EXPECT_EQ(bounded_count, full_count);
}

TEST(ScaleEquivalence, seed_bounds_keep_the_seeds_of_generated_cars) {
  for (double factor : {0.03, 0.1, 0.3, 1.0}) {
    SCOPED_TRACE(factor);
    SeedOptions options;
    options.distance_factor = factor;
    expect_same_seeds(cars().abstractions, options);
  }
}

TEST(ScaleEquivalence, seed_bounds_keep_the_seeds_of_the_fixtures) {
  SeedOptions options;
  expect_same_seeds(test::car_abstractions(6), options);
  options.distance_factor = 100.0;  // every pair passes: the bounds never prune
  expect_same_seeds(test::car_abstractions(4, 2), options);
  options.distance_factor = 0.1;
  options.samples_per_surface = 8;
  expect_same_seeds(test::car_abstractions(5, 3), options);
}

void expect_same_shift(const Eigen::MatrixXd& X, const std::vector<int>& group, MeanShiftOptions options) {
  options.spatial_index = true;
  const MeanShiftResult indexed = constrained_mean_shift(X, group, options, 2);
  options.spatial_index = false;
  const MeanShiftResult full = constrained_mean_shift(X, group, options, 2);
  EXPECT_EQ(indexed.label, full.label);
  EXPECT_EQ(indexed.cluster_count, full.cluster_count);
  // Bit for bit: the same neighbours in the same order with the same arithmetic.
  EXPECT_TRUE(indexed.end_points == full.end_points);
  EXPECT_TRUE(indexed.modes == full.modes);
  EXPECT_EQ(indexed.max_iterations_used, full.max_iterations_used);
  EXPECT_EQ(indexed.converged, full.converged);
}

TEST(ScaleEquivalence, mean_shift_index_keeps_the_clusters_of_generated_cars) {
  const Generated& g = cars();
  const ClusteringInput input = prepare_clustering(g.collection, g.segmentation, g.abstractions, SeedOptions(), 2);
  ASSERT_GT(input.features.rows(), 100);
  for (double bandwidth : {0.01, 0.05, 0.2}) {
    SCOPED_TRACE(bandwidth);
    MeanShiftOptions options;
    options.bandwidth = bandwidth;
    expect_same_shift(input.features, input.seed, options);
  }
}

TEST(ScaleEquivalence, mean_shift_index_keeps_the_clusters_of_blobs) {
  Eigen::MatrixXd centres = Eigen::MatrixXd::Zero(4, 15);
  for (int b = 0; b < 4; ++b) centres(b, b) = 1.0;
  const Eigen::MatrixXd X = test::gaussian_blobs(centres, 30, 0.05);
  std::vector<int> groups(static_cast<std::size_t>(X.rows()));
  for (std::size_t i = 0; i < groups.size(); ++i) groups[i] = static_cast<int>(i % 37);  // groups across blobs
  MeanShiftOptions options;
  options.bandwidth = 0.1;
  expect_same_shift(X, test::singleton_groups(X.rows()), options);
  expect_same_shift(X, groups, options);
  options.neighbourhood_radius = 0.05;
  options.merge_radius = 0.2;
  expect_same_shift(X, test::singleton_groups(X.rows()), options);
}

TEST(ScaleEquivalence, label_modes_from_the_index_match_every_pair) {
  Eigen::MatrixXd centres = Eigen::MatrixXd::Zero(3, 5);
  for (int b = 0; b < 3; ++b) centres(b, b) = 0.3;
  const Eigen::MatrixXd end = test::gaussian_blobs(centres, 40, 0.04, 11);
  for (double merge : {0.0, 0.02, 0.1, 0.5}) {
    SCOPED_TRACE(merge);
    MeanShiftResult indexed, full;
    label_modes(end, merge, test::singleton_groups(end.rows()), &indexed, true);
    label_modes(end, merge, test::singleton_groups(end.rows()), &full, false);
    EXPECT_EQ(indexed.label, full.label);
    EXPECT_EQ(indexed.cluster_count, full.cluster_count);
  }
}

}  // namespace
}  // namespace cohandle
