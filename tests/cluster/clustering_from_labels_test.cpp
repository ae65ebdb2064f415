#include "cohandle/cluster/clustering_from_labels.h"

#include <stdexcept>

#include <gtest/gtest.h>

namespace cohandle {
namespace {

std::vector<SurfaceRef> refs(int n) {
  std::vector<SurfaceRef> r;
  for (int i = 0; i < n; ++i) r.push_back({0, 0, i});
  return r;
}

TEST(ClusteringFromLabels, compacts_ids_in_order_of_first_appearance) {
  const Clustering c = clustering_from_labels(refs(5), {7, 3, 7, -1, 3}, {0, 1, 2, 3, 4});
  EXPECT_EQ(c.cluster, (std::vector<int>{0, 1, 0, 2, 1}));
  EXPECT_EQ(c.cluster_count, 3);
  EXPECT_TRUE(c.seed_clusters.empty());  // every seed holds one surface
  EXPECT_EQ(c.surfaces.size(), 5u);
}

TEST(ClusteringFromLabels, seed_clusters_are_those_holding_seeds_of_two_or_more) {
  const Clustering c = clustering_from_labels(refs(5), {4, 4, 2, 9, 9}, {0, 0, 1, 2, 2});
  EXPECT_EQ(c.seed_clusters, (std::vector<int>{0, 2}));
  EXPECT_THROW(clustering_from_labels(refs(2), {0}, {0, 1}), std::invalid_argument);
}

TEST(MergeLabelsByGroup, joins_labels_of_one_group_transitively) {
  // Group 5 links labels 1 and 3, group 6 links 3 and 8: all become the smallest, 1.
  const auto out = merge_labels_by_group({1, 3, 3, 8, 0}, {5, 5, 6, 6, 7});
  EXPECT_EQ(out, (std::vector<int>{1, 1, 1, 1, 0}));
  EXPECT_THROW(merge_labels_by_group({1}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace cohandle
