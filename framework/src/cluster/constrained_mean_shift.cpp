#include "cohandle/core/format_number.h"
#include "cohandle/cluster/constrained_mean_shift.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "cohandle/cluster/clustering_from_labels.h"
#include "cohandle/core/parallel.h"
#include "feature_index.h"
#include "mean_shift_start.h"

namespace cohandle {

namespace {

// A basin is accepted when Eq. 2's Lipschitz bound in it is at most this (docs/clustering.md).
constexpr double kBasinContraction = 0.9;

}  // namespace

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
  if (starts_per_group < 0) {
    return fail("starts_per_group = " + std::to_string(starts_per_group) + " must be >= 0 (0: every point starts)");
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
  auto row = [&](int j) { return rows.data() + static_cast<std::size_t>(j) * d; };
  auto squared_distance = [&](int j, const Eigen::VectorXd& x) {
    const double* r = row(j);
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

  // One thread's state: N(x) (ascending), the squared distances to its members, the smallest of
  // them, the touched groups, and the cached candidate list of the index.
  struct Workspace {
    std::vector<char> in_group;
    std::vector<int> neighbourhood, candidates, touched;
    std::vector<std::pair<unsigned, double>> scratch;
    std::vector<double> d2, all_d2;
    double nearest = 0.0;
    Eigen::VectorXd centre, numerator;
    double candidate_reach = -1.0;  // no query yet
  };
  auto find_neighbourhood = [&](const Eigen::VectorXd& x, Workspace& w) {
    w.neighbourhood.clear();
    w.d2.clear();
    w.touched.clear();
    w.nearest = std::numeric_limits<double>::infinity();
    if (index) {
      // The candidates of a query at radius + reach around `centre` hold every point within the
      // radius of any x within `reach` of the centre, so the query is repeated only when the
      // shift has moved that far.
      if (!(w.candidate_reach >= 0.0) || (x - w.centre).norm() > w.candidate_reach * (1.0 - 1e-9)) {
        w.centre = x;
        w.candidate_reach = reach;
        // Their order decides only the order of the touched groups, which N(x) does not keep.
        index->candidates(x, radius + reach, &w.scratch, &w.candidates, false);
      }
      for (int j : w.candidates) {
        const int g = group_of[static_cast<std::size_t>(j)];
        if (w.in_group[static_cast<std::size_t>(g)]) continue;
        if (squared_distance(j, x) <= radius * radius) {
          w.in_group[static_cast<std::size_t>(g)] = 1;
          w.touched.push_back(g);
        }
      }
      // N(x) grows to every member of a touched group (YK14 §4.2), in ascending order: each
      // group's members are, and the groups are disjoint, so merging keeps it.
      for (int g : w.touched) {
        const std::vector<int>& m = members[static_cast<std::size_t>(g)];
        const auto middle = static_cast<std::ptrdiff_t>(w.neighbourhood.size());
        w.neighbourhood.insert(w.neighbourhood.end(), m.begin(), m.end());
        std::inplace_merge(w.neighbourhood.begin(), w.neighbourhood.begin() + middle, w.neighbourhood.end());
        w.in_group[static_cast<std::size_t>(g)] = 0;
      }
      for (int j : w.neighbourhood) {
        w.d2.push_back(squared_distance(j, x));
        w.nearest = std::min(w.nearest, w.d2.back());
      }
    } else {
      w.all_d2.resize(static_cast<std::size_t>(n));
      for (Eigen::Index j = 0; j < n; ++j) {
        w.all_d2[static_cast<std::size_t>(j)] = squared_distance(static_cast<int>(j), x);
        const int g = group_of[static_cast<std::size_t>(j)];
        if (w.all_d2[static_cast<std::size_t>(j)] <= radius * radius && !w.in_group[static_cast<std::size_t>(g)]) {
          w.in_group[static_cast<std::size_t>(g)] = 1;
          w.touched.push_back(g);
        }
      }
      // N(x) grows to every member of a touched group (YK14 §4.2).
      for (Eigen::Index j = 0; j < n; ++j) {
        if (w.in_group[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])]) {
          w.neighbourhood.push_back(static_cast<int>(j));
          w.d2.push_back(w.all_d2[static_cast<std::size_t>(j)]);
          w.nearest = std::min(w.nearest, w.d2.back());
        }
      }
      for (int g : w.touched) w.in_group[static_cast<std::size_t>(g)] = 0;
    }
  };
  // YK14 Eq. 2 over the neighbourhood found for x. The kernel values are scaled by
  // exp(c * nearest) so that far group members cannot underflow the denominator to zero; the
  // scale cancels in the ratio.
  auto shifted = [&](Workspace& w) {
    w.numerator.setZero(X.cols());
    double denominator = 0.0;
    for (std::size_t e = 0; e < w.neighbourhood.size(); ++e) {
      const double weight = std::exp(-c * (w.d2[e] - w.nearest));
      const double* r = row(w.neighbourhood[e]);
      for (std::size_t k = 0; k < d; ++k) w.numerator[static_cast<Eigen::Index>(k)] += weight * r[k];
      denominator += weight;
    }
    return Eigen::VectorXd(w.numerator / denominator);
  };
  auto new_workspace = [&] {
    Workspace w;
    w.in_group.assign(members.size(), 0);
    return w;
  };

  // Basins (MeanShiftOptions::basins, docs/clustering.md): balls around the end points of the
  // first member of each group in which Eq. 2 provably contracts to one fixed point; a later
  // start that enters one stops there.
  struct Basin {
    Eigen::VectorXd centre;
    double radius = 0.0;  // 0: none
  };
  std::vector<Basin> basin_of_group(options.basins ? members.size() : 0);
  auto certify = [&](const Eigen::VectorXd& e, Workspace& w) {
    Basin none;
    find_neighbourhood(e, w);
    if (w.neighbourhood.empty()) return none;
    const double delta = (shifted(w) - e).norm();  // |m(e) - e|
    // Where N(x) stays the same: every group with a member within radius + rho of e has one
    // within radius - rho.
    std::vector<double> closest(members.size(), std::numeric_limits<double>::infinity());
    for (int j = 0; j < static_cast<int>(n); ++j) {
      double& g = closest[static_cast<std::size_t>(group_of[static_cast<std::size_t>(j)])];
      g = std::min(g, squared_distance(j, e));
    }
    double rho = h;
    for (double g : closest) {
      const double dist = std::sqrt(g);
      if (dist <= radius + h) rho = std::min(rho, std::abs(dist - radius));
    }
    rho *= 1.0 - 1e-6;
    std::vector<double> dist(w.neighbourhood.size());
    double d_min = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < dist.size(); ++k) {
      dist[k] = std::sqrt(w.d2[k]);
      d_min = std::min(d_min, dist[k]);
    }
    for (int trial = 0; trial < 40 && rho > 0.0; ++trial, rho *= 0.8) {
      // For x within rho of e each weight lies in [b_k, a_k] (times a common scale), so the
      // weighted covariance, the Jacobian of Eq. 2 over 2c, is at most M / sum(b).
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(X.cols(), X.cols());
      double lower = 0.0;
      for (std::size_t k = 0; k < dist.size(); ++k) {
        const double near = std::max(0.0, dist[k] - rho), far = dist[k] + rho;
        const double ref = std::max(0.0, d_min - rho);
        const double a = std::exp(-c * (near * near - ref * ref));
        const double b = std::exp(-c * (far * far - ref * ref));
        Eigen::VectorXd v(X.cols());
        for (std::size_t q = 0; q < d; ++q) v[static_cast<Eigen::Index>(q)] = row(w.neighbourhood[k])[q] - e[static_cast<Eigen::Index>(q)];
        M.noalias() += a * v * v.transpose();
        lower += b;
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(M, Eigen::EigenvaluesOnly);
      const double lipschitz = 2.0 * c * solver.eigenvalues().maxCoeff() / lower * (1.0 + 1e-9);
      if (lipschitz <= kBasinContraction && delta <= (1.0 - lipschitz) * rho) return Basin{e, rho};
    }
    return none;
  };

  // A start's shift; a start that is not its group's first member stops in a basin of one of
  // the groups it touches.
  auto run_start = [&](std::size_t start, Workspace& w, bool use_basins) {
    Eigen::VectorXd x = X.row(static_cast<Eigen::Index>(start)).transpose();
    for (int it = 1; it <= options.max_iterations; ++it) {
      find_neighbourhood(x, w);
      iterations[start] = it;
      if (w.neighbourhood.empty()) {
        converged[start] = 1;
        break;
      }
      const Eigen::VectorXd m = shifted(w);
      const double step = (m - x).norm();
      x = m;
      if (step < options.tolerance) {
        converged[start] = 1;
        break;
      }
      if (use_basins) {
        // The basin of the lowest-numbered touched group that holds x, whatever the order of
        // the touched groups.
        const Basin* in = nullptr;
        int in_group_number = -1;
        for (int g : w.touched) {
          const Basin& b = basin_of_group[static_cast<std::size_t>(g)];
          if ((in_group_number < 0 || g < in_group_number) && b.radius > 0.0 &&
              (x - b.centre).norm() <= b.radius * (1.0 - 1e-9)) {
            in = &b;
            in_group_number = g;
          }
        }
        if (in) {
          x = in->centre;
          converged[start] = 1;
          break;
        }
      }
    }
    end.row(static_cast<Eigen::Index>(start)) = x.transpose();
  };

  // Starts (MeanShiftOptions::starts_per_group): per group larger than the limit, farthest-point
  // sampling from its first member; `stand_in` is, for every other member, its nearest start.
  std::vector<int> stand_in(static_cast<std::size_t>(n), -1);
  if (options.starts_per_group > 0) {
    const std::size_t limit = static_cast<std::size_t>(options.starts_per_group);
    for (const std::vector<int>& m : members) {
      if (m.size() <= limit) continue;
      std::vector<double> nearest_d2(m.size(), std::numeric_limits<double>::infinity());
      std::vector<int> nearest(m.size(), -1);
      std::vector<char> chosen(m.size(), 0);
      std::size_t next = 0;  // the first member
      for (std::size_t picked = 0; picked < limit; ++picked) {
        chosen[next] = 1;
        const Eigen::VectorXd s = X.row(m[next]).transpose();
        std::size_t farthest = 0;
        double farthest_d2 = -1.0;
        for (std::size_t k = 0; k < m.size(); ++k) {
          const double d2 = squared_distance(m[k], s);
          if (d2 < nearest_d2[k]) {
            nearest_d2[k] = d2;
            nearest[k] = m[next];
          }
          if (!chosen[k] && nearest_d2[k] > farthest_d2) {
            farthest_d2 = nearest_d2[k];
            farthest = k;
          }
        }
        next = farthest;
      }
      for (std::size_t k = 0; k < m.size(); ++k) {
        if (!chosen[k]) stand_in[static_cast<std::size_t>(m[k])] = nearest[k];
      }
    }
  }

  std::vector<char> is_first(static_cast<std::size_t>(n), 0);
  if (options.basins) {
    std::vector<std::size_t> firsts;
    for (const std::vector<int>& m : members) {
      if (m.size() > 1) firsts.push_back(static_cast<std::size_t>(m.front()));
    }
    for (std::size_t f : firsts) is_first[f] = 1;
    parallel_for(firsts.size(), threads, [&](std::size_t k) {
      Workspace w = new_workspace();
      run_start(firsts[k], w, false);
      if (converged[firsts[k]]) {
        basin_of_group[static_cast<std::size_t>(group_of[firsts[k]])] = certify(end.row(static_cast<Eigen::Index>(firsts[k])).transpose(), w);
      }
    });
  }
  parallel_for(static_cast<std::size_t>(n), threads, [&](std::size_t start) {
    if (is_first[start] || stand_in[start] >= 0) return;
    Workspace w = new_workspace();
    run_start(start, w, options.basins);
  });
  for (std::size_t j = 0; j < static_cast<std::size_t>(n); ++j) {
    if (stand_in[j] < 0) continue;
    const auto s = static_cast<std::size_t>(stand_in[j]);
    end.row(static_cast<Eigen::Index>(j)) = end.row(static_cast<Eigen::Index>(s));
    converged[j] = converged[s];
  }

  label_modes(std::move(end), merge, group, &result, options.spatial_index);
  result.max_iterations_used = *std::max_element(iterations.begin(), iterations.end());
  result.converged = std::all_of(converged.begin(), converged.end(), [](char v) { return v != 0; });
  return result;
}

}  // namespace cohandle
