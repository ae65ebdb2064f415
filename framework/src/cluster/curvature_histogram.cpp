#include "cohandle/cluster/curvature_histogram.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace cohandle {

CurvatureHistogram curvature_histogram(const Eigen::VectorXd& values, int bins, int top) {
  if (bins < 1 || top < 1 || top > bins) {
    throw std::invalid_argument("curvature_histogram: need 1 <= top <= bins, got bins = " + std::to_string(bins) +
                                ", top = " + std::to_string(top));
  }
  CurvatureHistogram out;
  out.counts.assign(static_cast<std::size_t>(bins), 0);
  std::vector<double> sum(static_cast<std::size_t>(bins), 0.0);
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    const double v = std::isfinite(values[i]) ? std::clamp(values[i], -1.0, 1.0) : 0.0;
    const int b = std::min(bins - 1, static_cast<int>(std::floor((v + 1.0) * 0.5 * bins)));
    ++out.counts[static_cast<std::size_t>(b)];
    sum[static_cast<std::size_t>(b)] += v;
  }
  std::vector<int> order(static_cast<std::size_t>(bins));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return out.counts[static_cast<std::size_t>(a)] > out.counts[static_cast<std::size_t>(b)];
  });
  out.top_bins.assign(order.begin(), order.begin() + top);
  out.top_means = Eigen::VectorXd::Zero(top);
  for (int t = 0; t < top; ++t) {
    const auto b = static_cast<std::size_t>(out.top_bins[static_cast<std::size_t>(t)]);
    if (out.counts[b] > 0) out.top_means[t] = sum[b] / out.counts[b];
  }
  return out;
}

}  // namespace cohandle
