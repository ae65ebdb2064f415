#include "cohandle/core/format_number.h"
#include "cohandle/cluster/constrained_mean_shift.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "cohandle/cluster/clustering_from_labels.h"
#include "cohandle/core/parallel.h"
#include "feature_index.h"
#include "mean_shift_start.h"

namespace cohandle {

bool MeanShiftOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(bandwidth > 0.0) || !std::isfinite(bandwidth)) return fail("bandwidth = " + format_number(bandwidth) + " must be finite and > 0");
  if (!(neighbourhood_radius >= 0.0) || !std::isfinite(neighbourhood_radius)) {
    return fail("neighbourhood_radius = " + format_number(neighbourhood_radius) + " must be finite and >= 0");
  }
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
  if (!(tolerance > 0.0) || !std::isfinite(tolerance)) return fail("tolerance = " + format_number(tolerance) + " must be finite and > 0");
  if (!(merge_radius >= 0.0) || !std::isfinite(merge_radius)) {
    return fail("merge_radius = " + format_number(merge_radius) + " must be finite and >= 0");
  }
  return true;
}

MeanShiftResult constrained_mean_shift(const Eigen::MatrixXd& X, const std::vector<int>& group,
                                       const MeanShiftOptions& options, int threads) {
  MeanShiftResult result;
  const cluster_internal::MeanShiftGroups groups = cluster_internal::start_mean_shift("mean shift", options, X, group, result);
  const Eigen::Index n = X.rows();
  if (n == 0) return result;
  const double h = options.bandwidth;
  const double c = 1.0 / (2.0 * h * h);
  const double radius = options.neighbourhood_radius > 0.0 ? options.neighbourhood_radius : 2.5 * h;
  const double merge = options.merge_radius > 0.0 ? options.merge_radius : 0.5 * h;

  // Members of each group, by group number.
  const std::vector<int>& group_of = groups.group_of;
  std::vector<std::vector<int>> members(groups.count);
  for (Eigen::Index i = 0; i < n; ++i) members[static_cast<std::size_t>(group_of[static_cast<std::size_t>(i)])].push_back(static_cast<int>(i));

  Eigen::MatrixXd end(n, X.cols());
  std::vector<int> iterations(static_cast<std::size_t>(n), 0);
  std::vector<char> converged(static_cast<std::size_t>(n), 0);
  // With the index, a step measures only the candidates within the radius and the members of
  // the groups they touch; without it, every point. Both visit N(x) in ascending order with the
  // same arithmetic, so the shifts are identical.
  std::unique_ptr<cluster_internal::FeatureIndex> index;
  if (options.spatial_index) index = std::make_unique<cluster_internal::FeatureIndex>(X);
  parallel_for(static_cast<std::size_t>(n), threads, [&](std::size_t start) {
    Eigen::VectorXd x = X.row(static_cast<Eigen::Index>(start)).transpose();
    std::vector<char> in_group(members.size());
    std::vector<int> neighbourhood, candidates, touched;
    std::vector<std::pair<unsigned, double>> scratch;
    std::vector<double> d2(static_cast<std::size_t>(n));
    for (int it = 1; it <= options.max_iterations; ++it) {
      neighbourhood.clear();
      double nearest = std::numeric_limits<double>::infinity();
      if (index) {
        index->candidates(x, radius, &scratch, &candidates);
        touched.clear();
        for (int j : candidates) {
          const double d = (X.row(j).transpose() - x).squaredNorm();
          const int g = group_of[static_cast<std::size_t>(j)];
          if (d <= radius * radius && !in_group[static_cast<std::size_t>(g)]) {
            in_group[static_cast<std::size_t>(g)] = 1;
            touched.push_back(g);
          }
        }
        // N(x) grows to every member of a touched group (YK14 §4.2).
        for (int g : touched) {
          const std::vector<int>& m = members[static_cast<std::size_t>(g)];
          neighbourhood.insert(neighbourhood.end(), m.begin(), m.end());
          in_group[static_cast<std::size_t>(g)] = 0;
        }
        std::sort(neighbourhood.begin(), neighbourhood.end());
        for (int j : neighbourhood) {
          d2[static_cast<std::size_t>(j)] = (X.row(j).transpose() - x).squaredNorm();
          nearest = std::min(nearest, d2[static_cast<std::size_t>(j)]);
        }
      } else {
        std::fill(in_group.begin(), in_group.end(), 0);
        for (Eigen::Index j = 0; j < n; ++j) {
          d2[static_cast<std::size_t>(j)] = (X.row(j).transpose() - x).squaredNorm();
          if (d2[static_cast<std::size_t>(j)] <= radius * radius) in_group[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])] = 1;
        }
        // N(x) grows to every member of a touched group (YK14 §4.2).
        for (Eigen::Index j = 0; j < n; ++j) {
          if (in_group[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])]) {
            neighbourhood.push_back(static_cast<int>(j));
            nearest = std::min(nearest, d2[static_cast<std::size_t>(j)]);
          }
        }
      }
      iterations[start] = it;
      if (neighbourhood.empty()) {
        converged[start] = 1;
        break;
      }
      // YK14 Eq. 2. The kernel values are scaled by exp(c * nearest) so that far group members
      // cannot underflow the denominator to zero; the scale cancels in the ratio.
      Eigen::VectorXd numerator = Eigen::VectorXd::Zero(X.cols());
      double denominator = 0.0;
      for (int j : neighbourhood) {
        const double w = std::exp(-c * (d2[static_cast<std::size_t>(j)] - nearest));
        numerator += w * X.row(j).transpose();
        denominator += w;
      }
      const Eigen::VectorXd m = numerator / denominator;
      const double step = (m - x).norm();
      x = m;
      if (step < options.tolerance) {
        converged[start] = 1;
        break;
      }
    }
    end.row(static_cast<Eigen::Index>(start)) = x.transpose();
  });

  label_modes(std::move(end), merge, group, &result, options.spatial_index);
  result.max_iterations_used = *std::max_element(iterations.begin(), iterations.end());
  result.converged = std::all_of(converged.begin(), converged.end(), [](char v) { return v != 0; });
  return result;
}

}  // namespace cohandle
