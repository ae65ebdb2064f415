#include "cohandle/segment/weld_vertices.h"

#include <array>
#include <cmath>
#include <map>

namespace cohandle {

std::vector<int> weld_vertices(const MatrixX3d& V, double tolerance) {
  const int n = static_cast<int>(V.rows());
  std::vector<int> rep(n);
  // Cells of the tolerance's size: a vertex within tolerance of another is in one of the 27
  // cells around it. An ordered map keeps the result independent of hashing.
  const double cell = tolerance > 0.0 ? tolerance : 1.0;
  std::map<std::array<long long, 3>, std::vector<int>> cells;
  for (int i = 0; i < n; ++i) {
    std::array<long long, 3> key{};
    for (int k = 0; k < 3; ++k) key[k] = static_cast<long long>(std::floor(V(i, k) / cell));
    int found = i;
    const int reach = tolerance > 0.0 ? 1 : 0;
    for (long long dx = -reach; dx <= reach; ++dx) {
      for (long long dy = -reach; dy <= reach; ++dy) {
        for (long long dz = -reach; dz <= reach; ++dz) {
          auto it = cells.find({key[0] + dx, key[1] + dy, key[2] + dz});
          if (it == cells.end()) continue;
          for (int j : it->second) {
            const bool close = tolerance > 0.0 ? (V.row(i) - V.row(j)).squaredNorm() <= tolerance * tolerance
                                               : V.row(i) == V.row(j);
            if (close && rep[j] < found) found = rep[j];
          }
        }
      }
    }
    rep[i] = found;
    cells[key].push_back(i);
  }
  return rep;
}

double bounding_box_diagonal(const MatrixX3d& V) {
  if (V.rows() == 0) return 0.0;
  return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
}

}  // namespace cohandle
