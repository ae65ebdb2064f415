#pragma once
// Union-find over the integers [0, parent.size()) kept in a parent array (parent[x] == x for a
// root), for the connected components of the core's graphs: segment pieces, mode merges,
// Hausdorff sub-clusters, the relation forest and coupling recall's identity classes.
#include <cstddef>
#include <vector>

namespace cohandle::detail {

/// The root of x's set, halving the path from x on the way.
inline int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

}  // namespace cohandle::detail
