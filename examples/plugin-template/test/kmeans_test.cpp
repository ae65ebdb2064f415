// The kmeans algorithm and stage, tested without the cohandle host.
#include <algorithm>
#include <limits>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include <cohandle/error.h>

#include "kmeans.h"
#include "kmeans_clusterer.h"

using namespace cohandle_kmeans;

namespace {

// `per_blob` points around each of `centres` (one row each), spread `sigma`; point i belongs to
// blob i / per_blob.
Eigen::MatrixXd blobs(const Eigen::MatrixXd& centres, int per_blob, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Eigen::MatrixXd x(centres.rows() * per_blob, centres.cols());
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    for (Eigen::Index c = 0; c < x.cols(); ++c) x(i, c) = centres(i / per_blob, c) + noise(rng);
  }
  return x;
}

std::vector<int> singletons(Eigen::Index n) {
  std::vector<int> g(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = static_cast<int>(i);
  return g;
}

// Features and seeds as the host prepares them for a clusterer.
cohandle::ClusteringInput clustering_input(const Eigen::MatrixXd& features, const std::vector<int>& seed) {
  cohandle::ClusteringInput in;
  in.features = features;
  in.seed = seed;
  in.seed_count = seed.empty() ? 0 : *std::max_element(seed.begin(), seed.end()) + 1;
  for (Eigen::Index i = 0; i < features.rows(); ++i) in.surfaces.push_back({static_cast<int>(i), 0, 0});
  return in;
}

nlohmann::json params(int clusters, long long seed = 0) {
  return {{"clusters", clusters}, {"restarts", 4}, {"max_iterations", 100}, {"standardize", true}, {"seed", seed}};
}

}  // namespace

TEST(KMeans, separates_well_separated_blobs) {
  Eigen::MatrixXd centres(3, 2);
  centres << 0, 0, 10, 0, 0, 10;
  const Eigen::MatrixXd x = blobs(centres, 20, 0.5, 1);
  KMeansOptions o;
  o.clusters = 3;
  const KMeansResult r = kmeans_groups(x, singletons(x.rows()), static_cast<int>(x.rows()), o, 42, 1);
  ASSERT_EQ(r.cluster_count, 3);
  EXPECT_TRUE(r.converged);
  for (int i = 0; i < x.rows(); ++i) {
    EXPECT_EQ(r.group_cluster[i], r.group_cluster[(i / 20) * 20]) << "point " << i << " left its blob";
  }
  EXPECT_EQ(std::set<int>(r.group_cluster.begin(), r.group_cluster.end()).size(), 3u);
}

TEST(KMeans, same_seeds_give_the_same_result_whatever_the_thread_count) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixXd x(200, 15);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = u(rng);
  KMeansOptions o;
  o.clusters = 7;
  o.restarts = 6;
  o.seed = 11;
  const std::vector<int> g = singletons(x.rows());
  const KMeansResult one = kmeans_groups(x, g, 200, o, 5, 1);
  const KMeansResult four = kmeans_groups(x, g, 200, o, 5, 4);
  EXPECT_EQ(one.group_cluster, four.group_cluster);
  EXPECT_EQ(one.energy, four.energy);
  EXPECT_EQ(kmeans_groups(x, g, 200, o, 5, 2).group_cluster, one.group_cluster);
}

TEST(KMeans, more_restarts_never_raise_the_energy) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Eigen::MatrixXd x(150, 3);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = u(rng);
  KMeansOptions o;
  o.clusters = 9;
  o.restarts = 1;
  const std::vector<int> g = singletons(x.rows());
  const double one_start = kmeans_groups(x, g, 150, o, 1, 1).energy;
  o.restarts = 8;  // the first start of eight is the single start above
  EXPECT_LE(kmeans_groups(x, g, 150, o, 1, 1).energy, one_start);
}

TEST(KMeans, never_splits_a_group_and_lowers_k_to_the_group_count) {
  Eigen::MatrixXd centres(2, 2);
  centres << 0, 0, 10, 10;
  const Eigen::MatrixXd x = blobs(centres, 10, 0.3, 2);
  // Groups mix both blobs: point i is in group i % 4.
  std::vector<int> g(20);
  for (int i = 0; i < 20; ++i) g[i] = i % 4;
  KMeansOptions o;
  o.clusters = 10;
  const KMeansResult r = kmeans_groups(x, g, 4, o, 9, 1);
  EXPECT_EQ(r.cluster_count, 4);
  ASSERT_EQ(r.group_cluster.size(), 4u);
}

TEST(KMeans, rejects_inconsistent_input) {
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(3, 2);
  KMeansOptions o;
  EXPECT_THROW(kmeans_groups(x, {0, 1}, 2, o, 0, 1), std::invalid_argument);
  EXPECT_THROW(kmeans_groups(x, {0, 1, 5}, 2, o, 0, 1), std::invalid_argument);
  o.restarts = 0;
  EXPECT_THROW(kmeans_groups(x, {0, 1, 1}, 2, o, 0, 1), std::invalid_argument);
  EXPECT_TRUE(kmeans_groups(Eigen::MatrixXd(0, 2), {}, 0, KMeansOptions{}, 0, 1).group_cluster.empty());
}

TEST(KMeansOptions, is_valid_names_the_field_and_its_value) {
  KMeansOptions o;
  std::string why;
  EXPECT_TRUE(o.is_valid(&why));
  o.max_iterations = -2;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_EQ(why, "max_iterations = -2 must be >= 1");
}

TEST(KMeansClusterer, clusters_surfaces_in_input_order_keeping_seeds_together) {
  Eigen::MatrixXd centres = Eigen::MatrixXd::Zero(2, 15);
  centres.row(1).setConstant(5.0);
  const Eigen::MatrixXd x = blobs(centres, 6, 0.1, 5);
  // Surfaces 0 and 1 form a seed cluster; every other surface is a seed of its own.
  std::vector<int> seed = {0, 0};
  for (int i = 2; i < 12; ++i) seed.push_back(i - 1);
  const cohandle::ClusteringInput in = clustering_input(x, seed);

  KMeansClusterer stage(params(2));
  cohandle::StageContext context;
  context.seed = 1;
  const cohandle::Clustering c = stage.cluster(in, context);
  ASSERT_EQ(c.surfaces.size(), in.surfaces.size());
  for (std::size_t i = 0; i < c.surfaces.size(); ++i) EXPECT_EQ(c.surfaces[i].shape, in.surfaces[i].shape);
  EXPECT_EQ(c.cluster_count, 2);
  EXPECT_EQ(c.cluster[0], c.cluster[1]);
  for (int i = 0; i < 12; ++i) EXPECT_EQ(c.cluster[i] == c.cluster[0], i < 6) << i;
  EXPECT_EQ(c.seed_clusters, std::vector<int>{c.cluster[0]});

  context.threads = 3;
  EXPECT_EQ(stage.cluster(in, context).cluster, c.cluster);
}

TEST(KMeansClusterer, bad_features_are_an_input_error) {
  cohandle::ClusteringInput in = clustering_input(Eigen::MatrixXd::Zero(4, 15), {0, 1, 2, 3});
  in.features(2, 3) = std::numeric_limits<double>::quiet_NaN();
  KMeansClusterer stage(params(2));
  EXPECT_THROW(stage.cluster(in, cohandle::StageContext{}), cohandle::InputError);
}

TEST(KMeansClusterer, no_surfaces_give_an_empty_clustering) {
  KMeansClusterer stage(params(3));
  const cohandle::Clustering c = stage.cluster(clustering_input(Eigen::MatrixXd(0, 15), {}), cohandle::StageContext{});
  EXPECT_TRUE(c.surfaces.empty());
  EXPECT_EQ(c.cluster_count, 0);
}
