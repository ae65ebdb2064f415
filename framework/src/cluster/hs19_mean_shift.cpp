#include "cohandle/core/format_number.h"
#include "cohandle/cluster/hs19_mean_shift.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

#include "cohandle/cluster/clustering_from_labels.h"
#include "cohandle/core/parallel.h"
#include "mean_shift_start.h"

namespace cohandle {

bool Hs19MeanShiftOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(bandwidth)) return fail("bandwidth = " + format_number(bandwidth) + " must be finite and > 0");
  if (!positive(neighbourhood_radius)) {
    return fail("neighbourhood_radius = " + format_number(neighbourhood_radius) + " must be finite and > 0");
  }
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
  if (!positive(tolerance)) return fail("tolerance = " + format_number(tolerance) + " must be finite and > 0");
  if (!positive(merge_radius)) return fail("merge_radius = " + format_number(merge_radius) + " must be finite and > 0");
  return true;
}

MeanShiftResult hs19_mean_shift(const Eigen::MatrixXd& X, const std::vector<int>& group,
                                const Hs19MeanShiftOptions& options, int threads) {
  MeanShiftResult result;
  const cluster_internal::MeanShiftGroups groups =
      cluster_internal::start_mean_shift("HS19 mean shift", options, X, group, result);
  const Eigen::Index n = X.rows();
  if (n == 0) return result;
  const double h = options.bandwidth;
  const double r2 = options.neighbourhood_radius * options.neighbourhood_radius;
  // log K(d) as a function of the squared distance.
  auto log_kernel = [&](double d2) {
    return options.kernel == Hs19Kernel::Exponential ? -std::sqrt(d2) / h : -d2 / (h * h);
  };

  const std::vector<int>& group_of = groups.group_of;

  Eigen::MatrixXd end(n, X.cols());
  std::vector<int> iterations(static_cast<std::size_t>(n), 0);
  std::vector<char> converged(static_cast<std::size_t>(n), 0);
  parallel_for(static_cast<std::size_t>(n), threads, [&](std::size_t start) {
    Eigen::VectorXd x = X.row(static_cast<Eigen::Index>(start)).transpose();
    std::vector<char> touched(groups.count);
    std::vector<double> d2(static_cast<std::size_t>(n));
    for (int it = 1; it <= options.max_iterations; ++it) {
      std::fill(touched.begin(), touched.end(), 0);
      for (Eigen::Index j = 0; j < n; ++j) {
        d2[static_cast<std::size_t>(j)] = (X.row(j).transpose() - x).squaredNorm();
        if (d2[static_cast<std::size_t>(j)] <= r2) touched[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])] = 1;
      }
      iterations[start] = it;
      // The largest log-kernel is subtracted so that far group members cannot underflow the
      // denominator; the factor cancels in the ratio.
      double top = -std::numeric_limits<double>::infinity();
      for (Eigen::Index j = 0; j < n; ++j) {
        if (touched[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])]) {
          top = std::max(top, log_kernel(d2[static_cast<std::size_t>(j)]));
        }
      }
      if (!std::isfinite(top)) {  // N(x) empty: x stays where it is
        converged[start] = 1;
        break;
      }
      Eigen::VectorXd numerator = Eigen::VectorXd::Zero(X.cols());
      double denominator = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (!touched[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])]) continue;
        const double w = std::exp(log_kernel(d2[static_cast<std::size_t>(j)]) - top);  // HS19 Eq. 4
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

  label_modes(std::move(end), options.merge_radius, group, &result);
  result.max_iterations_used = *std::max_element(iterations.begin(), iterations.end());
  result.converged = std::all_of(converged.begin(), converged.end(), [](char v) { return v != 0; });
  return result;
}

}  // namespace cohandle
