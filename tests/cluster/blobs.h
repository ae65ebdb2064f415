#pragma once
// Gaussian blobs for the clustering tests, from a portable stream (Box-Muller on mt19937_64).
#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace cohandle::test {

/// `per_blob` points around each row of `centres` with isotropic standard deviation `sigma`;
/// rows ordered blob by blob, so point i belongs to blob i / per_blob.
inline Eigen::MatrixXd gaussian_blobs(const Eigen::MatrixXd& centres, int per_blob, double sigma, unsigned seed = 7) {
  std::mt19937_64 engine(seed);
  auto uniform = [&] { return (static_cast<double>(engine() >> 11) + 0.5) * 0x1.0p-53; };
  Eigen::MatrixXd X(centres.rows() * per_blob, centres.cols());
  for (Eigen::Index b = 0; b < centres.rows(); ++b) {
    for (int p = 0; p < per_blob; ++p) {
      for (Eigen::Index d = 0; d < centres.cols(); ++d) {
        const double g = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform());
        X(b * per_blob + p, d) = centres(b, d) + sigma * g;
      }
    }
  }
  return X;
}

inline std::vector<int> singleton_groups(Eigen::Index n) {
  std::vector<int> g(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = static_cast<int>(i);
  return g;
}

/// Whether `label` partitions the points exactly as blobs of `per_blob` consecutive rows do.
inline bool matches_blobs(const std::vector<int>& label, int per_blob) {
  for (std::size_t i = 0; i < label.size(); ++i) {
    for (std::size_t j = 0; j < label.size(); ++j) {
      const bool same_blob = i / static_cast<std::size_t>(per_blob) == j / static_cast<std::size_t>(per_blob);
      if (same_blob != (label[i] == label[j])) return false;
    }
  }
  return true;
}

}  // namespace cohandle::test
