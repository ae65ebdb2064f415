#include "cohandle/cluster/clustering_from_labels.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

namespace cohandle {

Clustering clustering_from_labels(const std::vector<SurfaceRef>& surfaces, const std::vector<int>& label,
                                  const std::vector<int>& seed) {
  if (label.size() != surfaces.size() || seed.size() != surfaces.size()) {
    throw std::invalid_argument("clustering_from_labels: " + std::to_string(label.size()) + " labels and " +
                                std::to_string(seed.size()) + " seed ids for " + std::to_string(surfaces.size()) +
                                " surfaces");
  }
  Clustering c;
  c.surfaces = surfaces;
  c.cluster.resize(label.size());
  std::map<int, int> compact;
  for (std::size_t i = 0; i < label.size(); ++i) {
    c.cluster[i] = compact.emplace(label[i], static_cast<int>(compact.size())).first->second;
  }
  c.cluster_count = static_cast<int>(compact.size());
  std::map<int, int> seed_size;
  for (int s : seed) ++seed_size[s];
  for (std::size_t i = 0; i < seed.size(); ++i) {
    if (seed_size[seed[i]] >= 2) c.seed_clusters.push_back(c.cluster[i]);
  }
  std::sort(c.seed_clusters.begin(), c.seed_clusters.end());
  c.seed_clusters.erase(std::unique(c.seed_clusters.begin(), c.seed_clusters.end()), c.seed_clusters.end());
  return c;
}

std::vector<int> merge_labels_by_group(const std::vector<int>& label, const std::vector<int>& group) {
  if (label.size() != group.size()) {
    throw std::invalid_argument("merge_labels_by_group: " + std::to_string(label.size()) + " labels for " +
                                std::to_string(group.size()) + " group ids");
  }
  // Union-find over the distinct labels; each group links the labels of its members.
  std::map<int, int> index;
  for (int l : label) index.emplace(l, 0);
  std::vector<int> value;
  for (auto& [l, i] : index) {
    i = static_cast<int>(value.size());
    value.push_back(l);
  }
  std::vector<int> parent(value.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int x) {
    while (parent[static_cast<std::size_t>(x)] != x) x = parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    return x;
  };
  std::map<int, int> first_of_group;
  for (std::size_t i = 0; i < label.size(); ++i) {
    const int li = index[label[i]];
    auto [it, inserted] = first_of_group.emplace(group[i], li);
    if (inserted) continue;
    int a = root(it->second), b = root(li);
    if (a == b) continue;
    // Roots are the smallest label of their set, since indices follow label order.
    if (b < a) std::swap(a, b);
    parent[static_cast<std::size_t>(b)] = a;
  }
  std::vector<int> out(label.size());
  for (std::size_t i = 0; i < label.size(); ++i) out[i] = value[static_cast<std::size_t>(root(index[label[i]]))];
  return out;
}

}  // namespace cohandle
