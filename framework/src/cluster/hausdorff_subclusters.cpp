#include "cohandle/cluster/hausdorff_subclusters.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

#include "../core/disjoint_sets.h"

namespace cohandle {

using detail::find_root;

Eigen::VectorXd hausdorff_thresholds(const Eigen::MatrixXd& h) {
  if (h.rows() != h.cols()) throw std::invalid_argument("hausdorff_thresholds: the distance matrix is not square");
  const Eigen::Index n = h.rows();
  Eigen::VectorXd D = Eigen::VectorXd::Zero(n);
  if (n < 2) return D;
  for (Eigen::Index i = 0; i < n; ++i) {
    double max_out = 0.0, max_in = 0.0;
    double min_out = std::numeric_limits<double>::infinity(), min_in = min_out;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (j == i) continue;
      max_out = std::max(max_out, h(i, j));
      min_out = std::min(min_out, h(i, j));
      max_in = std::max(max_in, h(j, i));
      min_in = std::min(min_in, h(j, i));
    }
    D[i] = (max_out + min_out + max_in + min_in) / 4.0;  // HS19 Eq. 2
  }
  return D;
}

std::vector<int> hausdorff_subclusters(const Eigen::MatrixXd& h, double scale) {
  if (!(scale > 0.0) || !std::isfinite(scale)) {
    throw std::invalid_argument("hausdorff_subclusters: scale must be finite and > 0");
  }
  const Eigen::VectorXd D = hausdorff_thresholds(h);
  const Eigen::Index n = h.rows();
  std::vector<int> parent(static_cast<std::size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = i + 1; j < n; ++j) {
      const double H = std::max(h(i, j), h(j, i));  // HS19 Eq. 1
      if (H < scale * std::min(D[i], D[j])) {
        const int a = find_root(parent, static_cast<int>(i)), b = find_root(parent, static_cast<int>(j));
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  }
  std::map<int, int> compact;
  std::vector<int> label(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    label[static_cast<std::size_t>(i)] =
        compact.emplace(find_root(parent, static_cast<int>(i)), static_cast<int>(compact.size())).first->second;
  }
  return label;
}

}  // namespace cohandle
