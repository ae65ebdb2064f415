// YK14 §4.4 Eq. 3: conditional Gaussians among handle DOFs.
#include "cohandle/learn/conditionals.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "cohandle/core/parallel.h"

namespace cohandle {
namespace {

// A handle's DOF values in one model (several instances of the handle in a model are averaged).
struct ModelValues {
  int shape = -1;
  int segment = -1;  ///< the segment of the handle's instances in this model, -2 when they differ
  std::array<double, kDofCount> value{};
  std::array<bool, kDofCount> defined{};
};

std::vector<ModelValues> per_model_values(const Handle& handle) {
  std::vector<ModelValues> out;
  std::vector<std::array<int, kDofCount>> counts;
  std::vector<HandleInstance> instances = handle.instances;
  std::stable_sort(instances.begin(), instances.end(),
                   [](const HandleInstance& a, const HandleInstance& b) { return a.shape < b.shape; });
  for (const HandleInstance& inst : instances) {
    if (out.empty() || out.back().shape != inst.shape) {
      out.push_back({});
      out.back().shape = inst.shape;
      out.back().segment = inst.segment;
      counts.push_back({});
    }
    if (out.back().segment != inst.segment) out.back().segment = -2;
    for (const auto& [dof, v] : inst.values) {
      const int k = static_cast<int>(dof);
      out.back().value[k] += v;
      out.back().defined[k] = true;
      ++counts.back()[k];
    }
  }
  for (std::size_t m = 0; m < out.size(); ++m) {
    for (int k = 0; k < kDofCount; ++k) {
      if (counts[m][k] > 0) out[m].value[k] /= counts[m][k];
    }
  }
  return out;
}

double strength_key(const Conditional& c) { return 1.0 - c.correlation * c.correlation; }

bool stronger(const Conditional& a, const Conditional& b) {
  const double ka = strength_key(a), kb = strength_key(b);
  if (ka != kb) return ka < kb;
  if (a.dependent_handle != b.dependent_handle) return a.dependent_handle < b.dependent_handle;
  if (a.dependent_dof != b.dependent_dof) return a.dependent_dof < b.dependent_dof;
  if (a.source_handle != b.source_handle) return a.source_handle < b.source_handle;
  return a.source_dof < b.source_dof;
}

// The z with P(|N(0, 1)| >= z) = p, by bisection on erfc (monotone; 200 halvings reach double
// precision from [0, 40]).
double two_sided_normal_quantile(double p) {
  double lo = 0.0, hi = 40.0;
  for (int k = 0; k < 200; ++k) {
    const double mid = 0.5 * (lo + hi);
    (std::erfc(mid / std::sqrt(2.0)) > p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

// Fisher's z of a sample correlation: atanh(rho) sqrt(n - 3) is ~N(0, 1) when there is none.
double fisher_z(double rho, int n) {
  if (n <= 3) return 0.0;
  const double r = std::min(std::abs(rho), 1.0 - 1e-15);
  return std::atanh(r) * std::sqrt(static_cast<double>(n - 3));
}

// Zero variance up to rounding: relative to the magnitude of the values.
bool has_variance(double std, double mean) { return std > 1e-9 * std::max(1.0, std::abs(mean)); }

// Union-find over variable ids, path halving.
int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

int variable_id(int handle, Dof dof) { return handle * kDofCount + static_cast<int>(dof); }

}  // namespace

RelationForest relation_forest(const std::vector<Conditional>& conditionals, double identity_tolerance,
                               double within_segment_tolerance) {
  int max_handle = -1;
  for (const Conditional& c : conditionals) max_handle = std::max({max_handle, c.dependent_handle, c.source_handle});
  std::vector<int> parent(static_cast<std::size_t>((max_handle + 1) * kDofCount));
  for (std::size_t v = 0; v < parent.size(); ++v) parent[v] = static_cast<int>(v);
  RelationForest forest;
  for (std::size_t k = 0; k < conditionals.size(); ++k) {
    const Conditional& c = conditionals[k];
    if (c.dependent_handle < 0 || c.source_handle < 0) continue;
    const int a = find_root(parent, variable_id(c.dependent_handle, c.dependent_dof));
    const int b = find_root(parent, variable_id(c.source_handle, c.source_dof));
    if (a == b) continue;
    parent[static_cast<std::size_t>(a)] = b;
    const double tolerance = c.same_segment ? std::max(identity_tolerance, within_segment_tolerance) : identity_tolerance;
    (strength_key(c) <= tolerance ? forest.identities : forest.significant).push_back(static_cast<int>(k));
  }
  return forest;
}

std::vector<Conditional> learn_conditionals(const std::vector<Handle>& handles, const LearnOptions& options,
                                            int threads) {
  std::vector<std::vector<ModelValues>> values(handles.size());
  // With condition_on "varying", variation below a DOF's fixing threshold (what YK14 deem too
  // limited to be a degree of freedom) is not conditioned on.
  const bool only_varying = options.condition_on == "varying";
  std::vector<std::array<bool, kDofCount>> varies(handles.size());
  for (std::size_t h = 0; h < handles.size(); ++h) {
    values[h] = per_model_values(handles[h]);
    varies[h].fill(false);
    for (const DofStatistics& d : handles[h].dofs) {
      varies[h][static_cast<int>(d.dof)] = d.std > 0 && (!only_varying || d.std >= d.threshold);
    }
  }
  const std::size_t min_models = static_cast<std::size_t>(std::max(2, options.min_shared_models));

  std::vector<std::vector<Conditional>> per_handle(handles.size());
  std::vector<long long> tests(handles.size(), 0);
  parallel_for(handles.size(), threads, [&](std::size_t i) {
    std::vector<Conditional>& out = per_handle[i];
    for (std::size_t j = 0; j < handles.size(); ++j) {
      if (j == i && !options.within_handle) continue;
      // Models holding both handles: merge of the two shape-sorted lists.
      std::vector<std::pair<const ModelValues*, const ModelValues*>> shared;
      for (std::size_t a = 0, b = 0; a < values[i].size() && b < values[j].size();) {
        if (values[i][a].shape < values[j][b].shape) {
          ++a;
        } else if (values[i][a].shape > values[j][b].shape) {
          ++b;
        } else {
          shared.emplace_back(&values[i][a++], &values[j][b++]);
        }
      }
      if (shared.size() < min_models) continue;
      bool same_segment = true;
      for (const auto& [vi, vj] : shared) same_segment = same_segment && vi->segment >= 0 && vi->segment == vj->segment;
      for (int di = 0; di < kDofCount; ++di) {
        for (int dj = 0; dj < kDofCount; ++dj) {
          if (!varies[i][di] || !varies[j][dj] || (i == j && di == dj)) continue;
          std::vector<std::pair<double, double>> xy;  // (k_i, k_j)
          for (const auto& [vi, vj] : shared) {
            if (vi->defined[di] && vj->defined[dj]) xy.emplace_back(vi->value[di], vj->value[dj]);
          }
          if (xy.size() < min_models) continue;
          const double n = static_cast<double>(xy.size());
          double mi = 0.0, mj = 0.0;
          for (const auto& [x, y] : xy) {
            mi += x;
            mj += y;
          }
          mi /= n;
          mj /= n;
          double sii = 0.0, sjj = 0.0, sij = 0.0;
          for (const auto& [x, y] : xy) {
            sii += (x - mi) * (x - mi);
            sjj += (y - mj) * (y - mj);
            sij += (x - mi) * (y - mj);
          }
          const double std_i = std::sqrt(sii / (n - 1.0)), std_j = std::sqrt(sjj / (n - 1.0));
          if (!has_variance(std_i, mi) || !has_variance(std_j, mj)) continue;
          ++tests[i];
          const double rho = std::clamp(sij / std::sqrt(sii * sjj), -1.0, 1.0);
          if (std::abs(rho) < options.min_correlation) continue;
          Conditional c;
          c.dependent_handle = static_cast<int>(i);
          c.dependent_dof = static_cast<Dof>(di);
          c.source_handle = static_cast<int>(j);
          c.source_dof = static_cast<Dof>(dj);
          c.mean_dependent = mi;
          c.mean_source = mj;
          c.slope = rho * std_i / std_j;                                 // YK14 Eq. 3, conditional mean
          c.residual_std = std_i * std::sqrt(std::max(0.0, 1.0 - rho * rho));  // and its spread
          c.correlation = rho;
          c.count = static_cast<int>(xy.size());
          c.same_segment = same_segment;
          out.push_back(c);
        }
      }
    }
  });

  // Thousands of DOF pairs are tested, so some correlate strongly by chance on a few models:
  // keep those significant at the family-wise level (Bonferroni over all tests).
  long long total = 0;
  for (long long t : tests) total += t;
  const double z_min = total > 0 ? two_sided_normal_quantile(options.significance / static_cast<double>(total)) : 0.0;
  std::vector<Conditional> all;
  for (auto& list : per_handle) {
    list.erase(std::remove_if(list.begin(), list.end(),
                              [&](const Conditional& c) { return fisher_z(c.correlation, c.count) < z_min; }),
               list.end());
    all.insert(all.end(), list.begin(), list.end());
  }
  std::sort(all.begin(), all.end(), stronger);

  // The cap keeps handles.json small; the relation forest's edges stay whatever the cap, so that
  // the most significant statistics are never cut (the forest of the kept list is the same).
  const RelationForest forest = relation_forest(all, options.identity_tolerance, options.identity_tolerance_within_segment);
  std::vector<char> keep(all.size(), 0);
  for (int k : forest.significant) keep[static_cast<std::size_t>(k)] = 1;
  for (int k : forest.identities) keep[static_cast<std::size_t>(k)] = 1;
  std::vector<int> taken(handles.size() * kDofCount, 0);
  for (std::size_t k = 0; k < all.size(); ++k) {
    // A DOF given the same DOF of the handle's mirror image (left and right wheels' radii) is kept
    // whatever the cap: it is what an edit of one side propagates to the other with.
    const Conditional& c = all[k];
    if (c.dependent_dof == c.source_dof && handles[static_cast<std::size_t>(c.dependent_handle)].symmetric_pair == c.source_handle) {
      keep[k] = 1;
      continue;
    }
    int& n = taken[static_cast<std::size_t>(variable_id(all[k].dependent_handle, all[k].dependent_dof))];
    if (n < options.max_conditionals_per_dof) {
      keep[k] = 1;
      ++n;
    }
  }
  std::vector<Conditional> kept;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (keep[k]) kept.push_back(all[k]);
  }
  return kept;
}

}  // namespace cohandle
