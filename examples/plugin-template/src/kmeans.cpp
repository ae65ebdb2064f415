#include "kmeans.h"

#include <algorithm>
#include <limits>
#include <random>
#include <stdexcept>

#include <cohandle/core/parallel.h>

namespace cohandle_kmeans {

namespace {

// A uniform double in [0, 1) from the engine's raw 64 bits; std::uniform_real_distribution is
// implementation-defined, and results must not change with the standard library.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

struct Start {
  std::vector<int> label;
  double energy = std::numeric_limits<double>::infinity();
  int iterations = 0;
  bool converged = false;
};

// Index of the point drawn with probability proportional to `weight` (all >= 0); the last point
// with positive weight when rounding leaves the draw past the total.
int draw(const Eigen::VectorXd& weight, std::mt19937_64& rng) {
  const double total = weight.sum();
  double r = uniform01(rng) * total;
  int last_positive = 0;
  for (int i = 0; i < weight.size(); ++i) {
    if (weight[i] <= 0.0) continue;
    last_positive = i;
    if (r < weight[i]) return i;
    r -= weight[i];
  }
  return last_positive;
}

// Squared distances of every mean to every centre: #groups x k.
Eigen::MatrixXd squared_distances(const Eigen::MatrixXd& means, const Eigen::MatrixXd& centres) {
  Eigen::MatrixXd d(means.rows(), centres.rows());
  for (Eigen::Index c = 0; c < centres.rows(); ++c) {
    d.col(c) = (means.rowwise() - centres.row(c)).rowwise().squaredNorm();
  }
  return d;
}

// One k-means++ start (Arthur & Vassilvitskii 2007, weighted by group size) followed by Lloyd
// iterations on the weighted group means.
Start run_start(const Eigen::MatrixXd& means, const Eigen::VectorXd& weight, int k, int max_iterations,
                std::mt19937_64& rng) {
  const Eigen::Index n = means.rows();
  Eigen::MatrixXd centres(k, means.cols());
  centres.row(0) = means.row(draw(weight, rng));
  Eigen::VectorXd nearest = (means.rowwise() - centres.row(0)).rowwise().squaredNorm();
  for (int c = 1; c < k; ++c) {
    Eigen::VectorXd w = weight.cwiseProduct(nearest);
    // All remaining points coincide with a centre: any point is as good as another.
    const int pick = w.sum() > 0.0 ? draw(w, rng) : draw(weight, rng);
    centres.row(c) = means.row(pick);
    nearest = nearest.cwiseMin((means.rowwise() - centres.row(c)).rowwise().squaredNorm());
  }

  Start s;
  s.label.assign(static_cast<std::size_t>(n), -1);
  for (s.iterations = 1; s.iterations <= max_iterations; ++s.iterations) {
    const Eigen::MatrixXd d = squared_distances(means, centres);
    bool moved = false;
    for (Eigen::Index g = 0; g < n; ++g) {
      Eigen::Index best = 0;
      d.row(g).minCoeff(&best);  // the first minimum: ties go to the lower centre
      if (s.label[g] != best) {
        s.label[g] = static_cast<int>(best);
        moved = true;
      }
    }
    if (!moved) {
      s.converged = true;
      break;
    }
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(k, means.cols());
    Eigen::VectorXd mass = Eigen::VectorXd::Zero(k);
    for (Eigen::Index g = 0; g < n; ++g) {
      sum.row(s.label[g]) += weight[g] * means.row(g);
      mass[s.label[g]] += weight[g];
    }
    for (int c = 0; c < k; ++c) {
      if (mass[c] > 0.0) {
        centres.row(c) = sum.row(c) / mass[c];
        continue;
      }
      // An empty cluster takes the group farthest from its centre, so k clusters survive.
      Eigen::Index far = 0;
      Eigen::VectorXd own(n);
      for (Eigen::Index g = 0; g < n; ++g) {
        own[g] = weight[g] > 0.0 ? (means.row(g) - centres.row(s.label[g])).squaredNorm() : -1.0;
      }
      own.maxCoeff(&far);
      centres.row(c) = means.row(far);
      s.label[far] = c;
    }
  }
  if (s.iterations > max_iterations) s.iterations = max_iterations;
  s.energy = 0.0;
  for (Eigen::Index g = 0; g < n; ++g) s.energy += weight[g] * (means.row(g) - centres.row(s.label[g])).squaredNorm();
  return s;
}

}  // namespace

bool KMeansOptions::is_valid(std::string* why) const {
  auto fail = [why](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (clusters < 1) return fail("clusters = " + std::to_string(clusters) + " must be >= 1");
  if (restarts < 1) return fail("restarts = " + std::to_string(restarts) + " must be >= 1");
  if (max_iterations < 1) return fail("max_iterations = " + std::to_string(max_iterations) + " must be >= 1");
  if (seed < 0) return fail("seed = " + std::to_string(seed) + " must be >= 0");
  return true;
}

KMeansResult kmeans_groups(const Eigen::MatrixXd& points, const std::vector<int>& group, int group_count,
                           const KMeansOptions& options, std::uint64_t run_seed, int threads) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument("kmeans: " + why);
  if (static_cast<Eigen::Index>(group.size()) != points.rows()) {
    throw std::invalid_argument("kmeans: " + std::to_string(group.size()) + " group ids for " +
                                std::to_string(points.rows()) + " points");
  }
  KMeansResult result;
  if (points.rows() == 0) return result;
  if (group_count < 1) throw std::invalid_argument("kmeans: group_count must be >= 1 when there are points");
  for (int g : group) {
    if (g < 0 || g >= group_count) {
      throw std::invalid_argument("kmeans: group id " + std::to_string(g) + " outside [0, " +
                                  std::to_string(group_count) + ")");
    }
  }

  Eigen::MatrixXd x = points;
  if (options.standardize) {
    const Eigen::RowVectorXd mean = x.colwise().mean();
    x.rowwise() -= mean;
    const Eigen::RowVectorXd sd = (x.colwise().squaredNorm() / static_cast<double>(x.rows())).cwiseSqrt();
    for (Eigen::Index c = 0; c < x.cols(); ++c) {
      if (sd[c] > 0.0) x.col(c) /= sd[c];  // a constant feature stays at 0
    }
  }

  Eigen::MatrixXd means = Eigen::MatrixXd::Zero(group_count, x.cols());
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(group_count);
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    means.row(group[i]) += x.row(i);
    weight[group[i]] += 1.0;
  }
  // Ids without members take part with weight 0: never drawn as centres, never counted.
  for (int g = 0; g < group_count; ++g) {
    if (weight[g] > 0.0) means.row(g) /= weight[g];
  }
  int used_groups = 0;
  for (int g = 0; g < group_count; ++g) used_groups += weight[g] > 0.0 ? 1 : 0;
  const int k = std::min(options.clusters, used_groups);

  std::vector<Start> starts(static_cast<std::size_t>(options.restarts));
  cohandle::parallel_for(starts.size(), threads, [&](std::size_t r) {
    // One stream per start from (run seed, option seed, start), so threads do not matter.
    std::seed_seq seq{static_cast<std::uint32_t>(run_seed), static_cast<std::uint32_t>(run_seed >> 32),
                      static_cast<std::uint32_t>(options.seed), static_cast<std::uint32_t>(options.seed >> 32),
                      static_cast<std::uint32_t>(r)};
    std::mt19937_64 rng(seq);
    starts[r] = run_start(means, weight, k, options.max_iterations, rng);
  });
  std::size_t best = 0;
  for (std::size_t r = 1; r < starts.size(); ++r) {
    if (starts[r].energy < starts[best].energy) best = r;
  }
  // The energy of the members: the group terms plus each member's spread around its group mean.
  double spread = 0.0;
  for (Eigen::Index i = 0; i < x.rows(); ++i) spread += (x.row(i) - means.row(group[i])).squaredNorm();

  result.group_cluster = starts[best].label;
  result.cluster_count = k;
  result.energy = starts[best].energy + spread;
  result.iterations = starts[best].iterations;
  result.converged = starts[best].converged;
  return result;
}

}  // namespace cohandle_kmeans
