// The scale-out shortcuts give the same clusterings as measuring every pair: the seed bounds
// (SeedOptions::bounds), the seed partners (SeedOptions::partners) where they select every pair,
// and the k-d tree of mean shift (MeanShiftOptions::spatial_index), on generated cars abstracted
// by primitive-fit and on the learn fixtures; and the mean shift is bit for bit Eq. 2 computed
// over every point with plain Eigen loops.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "cohandle/cluster/constrained_mean_shift.h"
#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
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

// Seeds with `options` as given and with SeedPartners::All.
void expect_seeds_of_all_pairs(const std::vector<Abstraction>& abstractions, SeedOptions options) {
  const auto surfaces = list_surfaces(abstractions);
  int count = 0, all_count = 0;
  const std::vector<int> seeds = seed_clusters(abstractions, surfaces, options, 2, &count);
  options.partners = SeedPartners::All;
  const std::vector<int> all = seed_clusters(abstractions, surfaces, options, 2, &all_count);
  EXPECT_EQ(seeds, all);
  EXPECT_EQ(count, all_count);
}

TEST(ScaleEquivalence, nearest_partners_covering_every_abstraction_are_all_pairs) {
  // 10 cars: each segment name has at most 10 abstractions, so 9 or more partners is every pair,
  // and auto below its threshold is all pairs.
  SeedOptions options;
  options.partners = SeedPartners::Nearest;
  options.partner_count = 9;
  expect_seeds_of_all_pairs(cars().abstractions, options);
  options.partner_count = 1000;
  expect_seeds_of_all_pairs(test::car_abstractions(6), options);
  options.partners = SeedPartners::Auto;
  options.partner_count = 1;
  options.all_partners_up_to = 10;
  expect_seeds_of_all_pairs(cars().abstractions, options);
}

TEST(ScaleEquivalence, few_nearest_partners_keep_the_seeds_of_generated_cars) {
  // On generated cars every pair of corresponding surfaces joins, so chains of near partners
  // reach the same seeds as every pair even with 3 partners per abstraction.
  SeedOptions options;
  options.partners = SeedPartners::Nearest;
  options.partner_count = 3;
  expect_seeds_of_all_pairs(cars().abstractions, options);
}

TEST(ScaleEquivalence, one_nearest_partner_keeps_one_surface_per_abstraction_in_a_seed) {
  SeedOptions options;
  options.partners = SeedPartners::Nearest;
  options.partner_count = 1;
  options.distance_factor = 100.0;  // every compared pair may join
  const auto& abstractions = cars().abstractions;
  const auto surfaces = list_surfaces(abstractions);
  int count = 0;
  const std::vector<int> seeds = seed_clusters(abstractions, surfaces, options, 2, &count);
  std::set<std::tuple<int, int, int>> seen;  // (seed, shape, segment)
  for (std::size_t i = 0; i < surfaces.size(); ++i) {
    EXPECT_TRUE(seen.insert({seeds[i], surfaces[i].shape, surfaces[i].segment}).second) << i;
  }
  // With one partner each, the 10 abstractions of a name still link up into chains, so a seed
  // joins surfaces of more than two shapes.
  std::vector<std::set<int>> shapes_of(static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < surfaces.size(); ++i) shapes_of[static_cast<std::size_t>(seeds[i])].insert(surfaces[i].shape);
  std::size_t largest = 0;
  for (const auto& s : shapes_of) largest = std::max(largest, s.size());
  EXPECT_GT(largest, 2u);
}

TEST(ScaleEquivalence, partner_options_are_checked) {
  SeedOptions options;
  std::string why;
  options.partner_count = 0;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("partner_count"), std::string::npos);
  options = SeedOptions();
  options.all_partners_up_to = 0;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("all_partners_up_to"), std::string::npos);
  EXPECT_EQ(seed_partners_from_string("nearest"), SeedPartners::Nearest);
  EXPECT_EQ(to_string(SeedPartners::All), "all");
  EXPECT_THROW(seed_partners_from_string("some"), InputError);
}

// YK14 Eq. 2 as the clusterer computed it before the scale-out work: every point measured at
// every step, N(x) in index order, Eigen row expressions. The end points of
// constrained_mean_shift must be these bit for bit.
Eigen::MatrixXd reference_end_points(const Eigen::MatrixXd& X, const std::vector<int>& group, const MeanShiftOptions& o) {
  const Eigen::Index n = X.rows();
  const double c = 1.0 / (2.0 * o.bandwidth * o.bandwidth);
  const double radius = o.neighbourhood_radius > 0.0 ? o.neighbourhood_radius : 2.5 * o.bandwidth;
  const int groups = group.empty() ? 0 : *std::max_element(group.begin(), group.end()) + 1;
  Eigen::MatrixXd end(n, X.cols());
  for (Eigen::Index start = 0; start < n; ++start) {
    Eigen::VectorXd x = X.row(start).transpose();
    for (int it = 1; it <= o.max_iterations; ++it) {
      std::vector<char> touched(static_cast<std::size_t>(groups), 0);
      std::vector<double> d2(static_cast<std::size_t>(n));
      for (Eigen::Index j = 0; j < n; ++j) {
        d2[static_cast<std::size_t>(j)] = (X.row(j).transpose() - x).squaredNorm();
        if (d2[static_cast<std::size_t>(j)] <= radius * radius) touched[static_cast<std::size_t>(group[static_cast<std::size_t>(j)])] = 1;
      }
      double nearest = std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < n; ++j) {
        if (touched[static_cast<std::size_t>(group[static_cast<std::size_t>(j)])]) nearest = std::min(nearest, d2[static_cast<std::size_t>(j)]);
      }
      if (!std::isfinite(nearest)) break;
      Eigen::VectorXd numerator = Eigen::VectorXd::Zero(X.cols());
      double denominator = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (!touched[static_cast<std::size_t>(group[static_cast<std::size_t>(j)])]) continue;
        const double w = std::exp(-c * (d2[static_cast<std::size_t>(j)] - nearest));
        numerator += w * X.row(j).transpose();
        denominator += w;
      }
      const Eigen::VectorXd m = numerator / denominator;
      const double step = (m - x).norm();
      x = m;
      if (step < o.tolerance) break;
    }
    end.row(start) = x.transpose();
  }
  return end;
}

TEST(ScaleEquivalence, mean_shift_is_eq2_over_every_point_on_generated_cars) {
  const Generated& g = cars();
  const ClusteringInput input = prepare_clustering(g.collection, g.segmentation, g.abstractions, SeedOptions(), 2);
  for (double bandwidth : {0.01, 0.05}) {
    SCOPED_TRACE(bandwidth);
    MeanShiftOptions options;
    options.bandwidth = bandwidth;
    options.basins = false;
    const MeanShiftResult r = constrained_mean_shift(input.features, input.seed, options, 2);
    EXPECT_TRUE(r.end_points == reference_end_points(input.features, input.seed, options));
  }
}

// Basins change only where a start stops, by at most (0.9 tolerance + |m(e) - e|) / 0.1, with
// |m(e) - e| below the tolerance for a converged e: well under 1e-4 here.
double expect_basins_keep_the_clusters(const Eigen::MatrixXd& X, const std::vector<int>& group, MeanShiftOptions options) {
  options.basins = true;
  const MeanShiftResult fast = constrained_mean_shift(X, group, options, 2);
  options.basins = false;
  const MeanShiftResult full = constrained_mean_shift(X, group, options, 2);
  EXPECT_EQ(fast.label, full.label);
  EXPECT_EQ(fast.cluster_count, full.cluster_count);
  EXPECT_EQ(fast.converged, full.converged);
  const double bound = (0.9 * options.tolerance + options.tolerance) / 0.1;
  const double moved = (fast.end_points - full.end_points).rowwise().norm().maxCoeff();
  EXPECT_LE(moved, bound);
  EXPECT_LE(fast.max_iterations_used, full.max_iterations_used);
  return moved;
}

TEST(ScaleEquivalence, mean_shift_basins_keep_the_clusters_of_generated_cars) {
  const Generated& g = cars();
  const ClusteringInput input = prepare_clustering(g.collection, g.segmentation, g.abstractions, SeedOptions(), 2);
  for (double bandwidth : {0.01, 0.03, 0.05}) {
    SCOPED_TRACE(bandwidth);
    MeanShiftOptions options;
    options.bandwidth = bandwidth;
    EXPECT_GT(expect_basins_keep_the_clusters(input.features, input.seed, options), 0.0);  // some start stopped early
  }
}

TEST(ScaleEquivalence, mean_shift_basins_do_not_depend_on_the_thread_count) {
  const Generated& g = cars();
  const ClusteringInput input = prepare_clustering(g.collection, g.segmentation, g.abstractions, SeedOptions(), 2);
  const MeanShiftResult one = constrained_mean_shift(input.features, input.seed, MeanShiftOptions(), 1);
  const MeanShiftResult three = constrained_mean_shift(input.features, input.seed, MeanShiftOptions(), 3);
  EXPECT_EQ(one.label, three.label);
  EXPECT_TRUE(one.end_points == three.end_points);
  EXPECT_EQ(one.max_iterations_used, three.max_iterations_used);
}

TEST(ScaleEquivalence, mean_shift_basins_keep_the_clusters_of_blobs) {
  Eigen::MatrixXd centres = Eigen::MatrixXd::Zero(4, 15);
  for (int b = 0; b < 4; ++b) centres(b, b) = 1.0;
  const Eigen::MatrixXd X = test::gaussian_blobs(centres, 30, 0.05);
  std::vector<int> blob_groups(static_cast<std::size_t>(X.rows())), mixed(static_cast<std::size_t>(X.rows()));
  for (std::size_t i = 0; i < mixed.size(); ++i) {
    blob_groups[i] = static_cast<int>(i / 10);  // groups of 10 points within a blob
    mixed[i] = static_cast<int>(i % 37);        // groups across blobs
  }
  MeanShiftOptions options;
  options.bandwidth = 0.1;
  EXPECT_GT(expect_basins_keep_the_clusters(X, blob_groups, options), 0.0);
  EXPECT_GT(expect_basins_keep_the_clusters(X, mixed, options), 0.0);
  options.bandwidth = 0.03;  // points about two bandwidths apart: few shifts enter a basin
  expect_basins_keep_the_clusters(X, blob_groups, options);
}

TEST(ScaleEquivalence, mean_shift_starts_per_group_above_every_group_changes_nothing) {
  const Generated& g = cars();
  const ClusteringInput input = prepare_clustering(g.collection, g.segmentation, g.abstractions, SeedOptions(), 2);
  std::map<int, int> size;
  for (int s : input.seed) ++size[s];
  int largest = 0;
  for (const auto& entry : size) largest = std::max(largest, entry.second);
  MeanShiftOptions options;
  options.starts_per_group = 0;
  const MeanShiftResult all = constrained_mean_shift(input.features, input.seed, options, 2);
  options.starts_per_group = largest;
  const MeanShiftResult limited = constrained_mean_shift(input.features, input.seed, options, 2);
  EXPECT_EQ(limited.label, all.label);
  EXPECT_TRUE(limited.end_points == all.end_points);
}

TEST(ScaleEquivalence, mean_shift_with_few_starts_per_group_keeps_the_clusters) {
  const Generated& g = cars();
  const ClusteringInput input = prepare_clustering(g.collection, g.segmentation, g.abstractions, SeedOptions(), 2);
  std::map<int, std::vector<int>> members;
  for (std::size_t i = 0; i < input.seed.size(); ++i) members[input.seed[i]].push_back(static_cast<int>(i));
  MeanShiftOptions options;
  options.starts_per_group = 0;
  const MeanShiftResult all = constrained_mean_shift(input.features, input.seed, options, 2);
  for (int starts : {1, 2}) {
    SCOPED_TRACE(starts);
    options.starts_per_group = starts;
    const MeanShiftResult few = constrained_mean_shift(input.features, input.seed, options, 2);
    EXPECT_EQ(few.label, all.label);
    // A group's first member always starts and ends where it ends with every start; the others
    // end where one of the group's starts ended.
    for (const auto& [group, m] : members) {
      EXPECT_TRUE(few.end_points.row(m.front()) == all.end_points.row(m.front())) << group;
      std::set<std::vector<double>> ends;
      for (int j : m) {
        const Eigen::VectorXd e = few.end_points.row(j).transpose();
        ends.insert(std::vector<double>(e.data(), e.data() + e.size()));
      }
      EXPECT_LE(ends.size(), static_cast<std::size_t>(starts)) << group;
    }
  }
  options.starts_per_group = -1;
  std::string why;
  EXPECT_FALSE(options.is_valid(&why));
  EXPECT_NE(why.find("starts_per_group"), std::string::npos) << why;
}

TEST(ScaleEquivalence, mean_shift_starts_are_the_farthest_members) {
  // One group of five points on a line; two starts: the first member and the farthest from it.
  Eigen::MatrixXd X = Eigen::MatrixXd::Zero(5, 2);
  X.col(0) << 0.0, 0.1, 0.45, 0.2, 1.0;
  MeanShiftOptions options;
  options.bandwidth = 0.05;
  options.basins = false;
  options.starts_per_group = 2;
  const MeanShiftResult r = constrained_mean_shift(X, {7, 7, 7, 7, 7}, options, 1);
  options.starts_per_group = 0;
  const MeanShiftResult every = constrained_mean_shift(X, {7, 7, 7, 7, 7}, options, 1);
  // Starts 0.0 and 1.0; 0.1, 0.2 and 0.45 (0.45 from the first, 0.55 from the second) end with 0.0.
  EXPECT_TRUE(r.end_points.row(0) == every.end_points.row(0));
  EXPECT_TRUE(r.end_points.row(4) == every.end_points.row(4));
  EXPECT_TRUE(r.end_points.row(1) == every.end_points.row(0));
  EXPECT_TRUE(r.end_points.row(3) == every.end_points.row(0));
  EXPECT_TRUE(r.end_points.row(2) == every.end_points.row(0));
  EXPECT_EQ(r.label, every.label);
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
