#include <gtest/gtest.h>

#include "cohandle/learn/cluster_metrics.h"

using namespace cohandle;

TEST(ClusteringAccuracy, is_one_for_a_relabelled_identical_partition) {
  EXPECT_DOUBLE_EQ(clustering_accuracy({5, 5, 2, 2, 9}, {0, 0, 1, 1, 2}), 1.0);
}

TEST(ClusteringAccuracy, counts_the_best_one_to_one_mapping) {
  // Cluster 0 holds three of label 0 and one of label 1; cluster 1 holds two of label 1.
  EXPECT_DOUBLE_EQ(clustering_accuracy({0, 0, 0, 0, 1, 1}, {0, 0, 0, 1, 1, 1}), 5.0 / 6.0);
  // One cluster for everything matches only the largest label.
  EXPECT_DOUBLE_EQ(clustering_accuracy({0, 0, 0, 0}, {0, 1, 2, 2}), 0.5);
  // Every item alone: each cluster can match one label only.
  EXPECT_DOUBLE_EQ(clustering_accuracy({0, 1, 2, 3}, {0, 0, 1, 1}), 0.5);
}

TEST(ClusteringAccuracy, rejects_mismatched_input) {
  EXPECT_THROW(clustering_accuracy({0, 1}, {0}), std::invalid_argument);
  EXPECT_THROW(clustering_accuracy({-1}, {0}), std::invalid_argument);
}

TEST(AdjustedRandIndex, known_values) {
  EXPECT_DOUBLE_EQ(adjusted_rand_index({0, 0, 1, 1}, {1, 1, 0, 0}), 1.0);
  // Classic example: ARI of {0,0,1,1} vs {0,0,1,2} is 4/7 ... computed from the pair counts.
  // index = 1, rows = 2, cols = 1, total = 6, expected = 1/3, max = 1.5 -> (1 - 1/3) / (1.5 - 1/3) = 4/7.
  EXPECT_NEAR(adjusted_rand_index({0, 0, 1, 1}, {0, 0, 1, 2}), 4.0 / 7.0, 1e-12);
  EXPECT_LT(adjusted_rand_index({0, 1, 0, 1, 0, 1}, {0, 0, 0, 1, 1, 1}), 0.1);
}

TEST(MaxWeightAssignment, finds_the_optimum_on_a_rectangular_matrix) {
  std::vector<std::vector<double>> w = {{1, 9, 2}, {8, 7, 1}};
  std::vector<int> a = max_weight_assignment(w);
  ASSERT_EQ(a.size(), 2u);
  EXPECT_EQ(a[0], 1);
  EXPECT_EQ(a[1], 0);
  std::vector<std::vector<double>> tall = {{3}, {5}, {4}};
  a = max_weight_assignment(tall);
  EXPECT_EQ(a, (std::vector<int>{-1, 0, -1}));
}
