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
  // The features row by row, so that a neighbour's 15 values are adjacent in memory (a row of
  // the column-major X is spread over 15 columns). The squared distances and the weighted sums
  // add the columns in the same order as Eigen's loops over a row of X did, so the shifts are
  // bit for bit what they were.
  const std::size_t d = static_cast<std::size_t>(X.cols());
  std::vector<double> rows(static_cast<std::size_t>(n) * d);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (std::size_t k = 0; k < d; ++k) rows[static_cast<std::size_t>(j) * d + k] = X(j, static_cast<Eigen::Index>(k));
  }
  auto squared_distance = [&](int j, const Eigen::VectorXd& x) {
    const double* r = rows.data() + static_cast<std::size_t>(j) * d;
    double sum = 0.0;
    for (std::size_t k = 0; k < d; ++k) {
      const double t = r[k] - x[static_cast<Eigen::Index>(k)];
      sum += t * t;
    }
    return sum;
  };
  // With the index, a step measures only the candidates within the radius and the members of
  // the groups they touch; without it, every point. Both visit N(x) in ascending order with the
  // same arithmetic, so the shifts are identical.
  const double reach = 0.5 * radius;
  std::unique_ptr<cluster_internal::FeatureIndex> index;
  if (options.spatial_index) index = std::make_unique<cluster_internal::FeatureIndex>(X);
  parallel_for(static_cast<std::size_t>(n), threads, [&](std::size_t start) {
    Eigen::VectorXd x = X.row(static_cast<Eigen::Index>(start)).transpose();
    std::vector<char> in_group(members.size());
    std::vector<int> neighbourhood, candidates, touched;
    std::vector<std::pair<unsigned, double>> scratch;
    std::vector<double> d2;        // per entry of neighbourhood
    std::vector<double> all_d2;    // per point, without the index
    Eigen::VectorXd numerator(X.cols());
    Eigen::VectorXd centre;
    double candidate_reach = -1.0;  // no query yet
    for (int it = 1; it <= options.max_iterations; ++it) {
      neighbourhood.clear();
      d2.clear();
      double nearest = std::numeric_limits<double>::infinity();
      if (index) {
        // The candidates of a query at radius + reach around `centre` hold every point within
        // the radius of any x within `reach` of the centre, so the query is repeated only when
        // the shift has moved that far.
        if (!(candidate_reach >= 0.0) || (x - centre).norm() > candidate_reach * (1.0 - 1e-9)) {
          centre = x;
          candidate_reach = reach;
          index->candidates(x, radius + reach, &scratch, &candidates);
        }
        touched.clear();
        for (int j : candidates) {
          const int g = group_of[static_cast<std::size_t>(j)];
          if (in_group[static_cast<std::size_t>(g)]) continue;
          if (squared_distance(j, x) <= radius * radius) {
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
        if (touched.size() > 1) std::sort(neighbourhood.begin(), neighbourhood.end());
        for (int j : neighbourhood) {
          d2.push_back(squared_distance(j, x));
          nearest = std::min(nearest, d2.back());
        }
      } else {
        all_d2.resize(static_cast<std::size_t>(n));
        std::fill(in_group.begin(), in_group.end(), 0);
        for (Eigen::Index j = 0; j < n; ++j) {
          all_d2[static_cast<std::size_t>(j)] = squared_distance(static_cast<int>(j), x);
          if (all_d2[static_cast<std::size_t>(j)] <= radius * radius) in_group[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])] = 1;
        }
        // N(x) grows to every member of a touched group (YK14 §4.2).
        for (Eigen::Index j = 0; j < n; ++j) {
          if (in_group[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])]) {
            neighbourhood.push_back(static_cast<int>(j));
            d2.push_back(all_d2[static_cast<std::size_t>(j)]);
            nearest = std::min(nearest, d2.back());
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
      numerator.setZero();
      double denominator = 0.0;
      for (std::size_t e = 0; e < neighbourhood.size(); ++e) {
        const double w = std::exp(-c * (d2[e] - nearest));
        const double* r = rows.data() + static_cast<std::size_t>(neighbourhood[e]) * d;
        for (std::size_t k = 0; k < d; ++k) numerator[static_cast<Eigen::Index>(k)] += w * r[k];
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
