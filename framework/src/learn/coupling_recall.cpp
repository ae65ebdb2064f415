#include "cohandle/learn/coupling_recall.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <set>

#include "cohandle/error.h"
#include "cohandle/learn/conditionals.h"
#include "cohandle/learn/surface_truth.h"
#include "../core/disjoint_sets.h"

namespace cohandle {

bool CouplingRecallOptions::is_valid(std::string* why) const {
  auto fail = [&](const std::string& text) {
    if (why) *why = text;
    return false;
  };
  if (!(top_fraction >= 0.0 && top_fraction <= 1.0)) return fail("top_fraction must be in [0, 1]");
  if (min_top < 1) return fail("min_top must be >= 1");
  if (!(min_instance_share > 0.0 && min_instance_share <= 1.0)) return fail("min_instance_share must be in (0, 1]");
  if (!(in_plane_deg >= 0.0 && in_plane_deg < 90.0)) return fail("in_plane_deg must be in [0, 90)");
  if (!(min_witness_agreement >= -1.0 && min_witness_agreement <= 1.0)) {
    return fail("min_witness_agreement must be in [-1, 1]");
  }
  return true;
}

std::vector<std::vector<std::string>> handle_truth_surfaces(const Collection& collection,
                                                            const std::vector<Abstraction>& abstractions,
                                                            const HandleModel& model, double min_instance_share) {
  if (!(min_instance_share > 0.0 && min_instance_share <= 1.0)) {
    throw InputError("min_instance_share must be in (0, 1]");
  }
  if (!collection.truth) throw InputError("coupling recall needs a collection with ground truth (a generated one)");
  std::vector<SurfaceRef> refs;
  for (const Handle& h : model.handles) {
    for (const HandleInstance& i : h.instances) refs.push_back({i.shape, i.segment, i.surface});
  }
  const std::vector<int> truth = surface_truth_ids(collection, abstractions, refs);
  const auto& names = collection.truth->surface_names;
  std::vector<std::vector<std::string>> out(model.handles.size());
  std::size_t next = 0;
  for (std::size_t h = 0; h < model.handles.size(); ++h) {
    std::map<int, int> votes;
    const std::size_t n = model.handles[h].instances.size();
    for (std::size_t k = 0; k < n; ++k, ++next) {
      if (truth[next] >= 0) ++votes[truth[next]];
    }
    std::set<std::string> kept;
    for (const auto& [id, count] : votes) {
      if (static_cast<double>(count) >= min_instance_share * static_cast<double>(n) &&
          static_cast<std::size_t>(id) < names.size()) {
        kept.insert(names[static_cast<std::size_t>(id)]);
      }
    }
    out[h].assign(kept.begin(), kept.end());
  }
  return out;
}

HandleTruthAgreement handle_truth_agreement(const Collection& collection, const std::vector<Abstraction>& abstractions,
                                            const HandleModel& model) {
  if (!collection.truth) throw InputError("coupling recall needs a collection with ground truth (a generated one)");
  std::vector<SurfaceRef> refs;
  for (const Handle& h : model.handles) {
    for (const HandleInstance& i : h.instances) refs.push_back({i.shape, i.segment, i.surface});
  }
  const std::vector<int> truth = surface_truth_ids(collection, abstractions, refs);
  const GroundTruth& g = *collection.truth;
  // The truth surfaces' own DOFs, per (shape, truth id), in the instance values' frame.
  std::map<std::pair<int, int>, std::map<Dof, double>> measured;
  const auto truth_dofs = [&](int shape, int id) -> const std::map<Dof, double>& {
    auto it = measured.find({shape, id});
    if (it != measured.end()) return it->second;
    const auto s = static_cast<std::size_t>(shape);
    std::map<Dof, double> values = truth_surface_dofs(collection.shapes[s].mesh, g.models[s].face_surface, id);
    const double scale = s < model.shape_scale.size() ? model.shape_scale[s] : 1.0;
    const double floor = s < model.shape_floor.size() ? model.shape_floor[s] : 0.0;
    if (values.count(Dof::Ty)) values[Dof::Ty] -= floor;
    for (auto& [dof, v] : values) v *= scale;  // truth_surface_dofs gives no angles
    return measured.emplace(std::make_pair(shape, id), std::move(values)).first->second;
  };
  HandleTruthAgreement out(model.handles.size());
  std::size_t next = 0;
  for (std::size_t h = 0; h < model.handles.size(); ++h) {
    std::map<std::pair<Dof, std::string>, std::vector<std::pair<double, double>>> pairs;
    for (const HandleInstance& i : model.handles[h].instances) {
      const int id = truth[next++];
      if (id < 0 || static_cast<std::size_t>(id) >= g.surface_names.size()) continue;
      const std::map<Dof, double>& own = truth_dofs(i.shape, id);
      for (const auto& [dof, value] : i.values) {
        const auto it = own.find(dof);
        if (it == own.end()) continue;  // truth_surface_dofs measures no angle
        pairs[{dof, g.surface_names[static_cast<std::size_t>(id)]}].emplace_back(value, it->second);
      }
    }
    for (const auto& [key, xy] : pairs) {
      if (xy.size() < 3) continue;
      const double n = static_cast<double>(xy.size());
      double mx = 0.0, my = 0.0;
      for (const auto& [x, y] : xy) {
        mx += x;
        my += y;
      }
      mx /= n;
      my /= n;
      double sxy = 0.0, sxx = 0.0, syy = 0.0;
      for (const auto& [x, y] : xy) {
        sxy += (x - mx) * (y - my);
        sxx += (x - mx) * (x - mx);
        syy += (y - my) * (y - my);
      }
      // A DOF that does not vary (a box face's span across its normal) agrees with nothing.
      if (!(sxx > 1e-18 * std::max(1.0, mx * mx)) || !(syy > 1e-18 * std::max(1.0, my * my))) continue;
      out[h][key] = sxy / std::sqrt(sxx * syy);
    }
  }
  return out;
}

CouplingRecall coupling_recall(const HandleModel& model, const std::vector<std::vector<std::string>>& handle_surfaces,
                               const std::vector<Coupling>& couplings, const std::vector<ParameterWitness>& witnesses,
                               const CouplingRecallOptions& options, const HandleTruthAgreement* agreement) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("coupling recall: " + why);
  if (handle_surfaces.size() != model.handles.size()) {
    throw InputError("coupling recall: " + std::to_string(handle_surfaces.size()) + " surface lists for " +
                     std::to_string(model.handles.size()) + " handles");
  }
  if (agreement && agreement->size() != model.handles.size()) {
    throw InputError("coupling recall: agreement for " + std::to_string(agreement->size()) + " handles, not " +
                     std::to_string(model.handles.size()));
  }
  // (handle, DOF) pairs witnessing each parameter.
  std::map<std::string, std::set<std::pair<int, Dof>>> witnessed;
  for (std::size_t h = 0; h < handle_surfaces.size(); ++h) {
    const std::set<std::string> stands_for(handle_surfaces[h].begin(), handle_surfaces[h].end());
    for (const ParameterWitness& w : witnesses) {
      for (Dof d : w.dofs) {
        const bool hit = std::any_of(w.surfaces.begin(), w.surfaces.end(), [&](const std::string& s) {
          if (stands_for.count(s) == 0) return false;
          if (!agreement || options.min_witness_agreement <= -1.0) return true;
          const auto& rho = (*agreement)[h];
          const auto it = rho.find({d, s});
          return it != rho.end() && it->second >= options.min_witness_agreement;
        });
        if (hit) witnessed[w.parameter].insert({static_cast<int>(h), d});
      }
    }
  }
  // Classes of DOF variables that the geometry says measure one quantity (forest identity edges).
  const std::size_t variables = model.handles.size() * static_cast<std::size_t>(kDofCount);
  const auto variable = [](int handle, Dof dof) { return handle * kDofCount + static_cast<int>(dof); };
  std::vector<int> parent(variables);
  std::iota(parent.begin(), parent.end(), 0);
  if (options.through_geometric_identities) {
    RelationForestOptions geometry;
    geometry.in_plane_deg = options.in_plane_deg;
    for (const Handle& h : model.handles) {
      geometry.symmetric_pair.push_back(h.symmetric_pair);
      geometry.plane_normal.push_back(h.family == SurfaceFamily::Plane ? h.normal : Eigen::Vector3d::Zero());
    }
    for (int k : model.identities) {
      if (k < 0 || static_cast<std::size_t>(k) >= model.conditionals.size()) continue;
      const Conditional& c = model.conditionals[static_cast<std::size_t>(k)];
      if (c.dependent_handle < 0 || c.source_handle < 0 ||
          static_cast<std::size_t>(std::max(c.dependent_handle, c.source_handle)) >= model.handles.size() ||
          !geometric_identity(c, geometry)) {
        continue;
      }
      const int a = detail::find_root(parent, variable(c.dependent_handle, c.dependent_dof));
      const int b = detail::find_root(parent, variable(c.source_handle, c.source_dof));
      if (a != b) parent[static_cast<std::size_t>(a)] = b;
    }
  }
  // Per parameter, the classes (roots) holding a witnessing DOF.
  std::map<std::string, std::set<int>> witnessed_class;
  for (const auto& [parameter, pairs] : witnessed) {
    for (const auto& [handle, dof] : pairs) witnessed_class[parameter].insert(detail::find_root(parent, variable(handle, dof)));
  }
  auto witnesses_of = [&](const std::string& parameter, int handle, Dof dof) {
    if (handle < 0 || static_cast<std::size_t>(handle) >= model.handles.size()) return false;
    auto it = witnessed_class.find(parameter);
    return it != witnessed_class.end() && it->second.count(detail::find_root(parent, variable(handle, dof))) > 0;
  };

  CouplingRecall result;
  // The ranked statistics: the relation forest (HandleModel::significant), or for a model that
  // does not carry it, every conditional in order.
  std::vector<int> ranked = model.significant;
  if (ranked.empty() && model.identities.empty()) {
    for (std::size_t k = 0; k < model.conditionals.size(); ++k) ranked.push_back(static_cast<int>(k));
  }
  const std::size_t total = ranked.size();
  const auto by_fraction = static_cast<std::size_t>(std::ceil(options.top_fraction * static_cast<double>(total)));
  const std::size_t top = std::min(total, std::max(static_cast<std::size_t>(options.min_top), by_fraction));
  result.top = static_cast<int>(top);
  result.couplings = static_cast<int>(couplings.size());
  result.recalled_by.assign(couplings.size(), -1);
  for (std::size_t r = 0; r < top; ++r) {
    const int k = ranked[r];
    if (k < 0 || static_cast<std::size_t>(k) >= model.conditionals.size()) {
      throw InputError("coupling recall: significant statistic " + std::to_string(r) + " names conditional " +
                       std::to_string(k) + ", which does not exist");
    }
    const Conditional& c = model.conditionals[static_cast<std::size_t>(k)];
    if (c.dependent_handle < 0 || static_cast<std::size_t>(c.dependent_handle) >= model.handles.size() ||
        c.source_handle < 0 || static_cast<std::size_t>(c.source_handle) >= model.handles.size()) {
      throw InputError("coupling recall: conditional " + std::to_string(k) + " names a missing handle");
    }
  }
  result.ranked = static_cast<int>(total);
  result.rank.assign(couplings.size(), -1);
  // Per coupling, the ranks within the first K whose statistic links its parameters.
  std::vector<std::vector<std::size_t>> links(couplings.size());
  for (std::size_t i = 0; i < couplings.size(); ++i) {
    const Coupling& coupling = couplings[i];
    // Past the first K only the first link's rank is wanted.
    for (std::size_t r = 0; r < total && (r < top || result.rank[i] < 0); ++r) {
      const int k = ranked[r];
      if (k < 0 || static_cast<std::size_t>(k) >= model.conditionals.size()) continue;
      const Conditional& c = model.conditionals[static_cast<std::size_t>(k)];
      const bool forward = witnesses_of(coupling.dependent, c.dependent_handle, c.dependent_dof) &&
                           witnesses_of(coupling.source, c.source_handle, c.source_dof);
      const bool backward = witnesses_of(coupling.source, c.dependent_handle, c.dependent_dof) &&
                            witnesses_of(coupling.dependent, c.source_handle, c.source_dof);
      if (!forward && !backward) continue;
      if (result.rank[i] < 0) result.rank[i] = static_cast<int>(r);
      if (r < top) links[i].push_back(r);
    }
  }
  if (!options.one_coupling_per_statistic) {
    for (std::size_t i = 0; i < couplings.size(); ++i) {
      if (!links[i].empty()) result.recalled_by[i] = ranked[links[i].front()];
    }
  } else {
    // A maximum matching of couplings to statistics (Kuhn's augmenting paths, couplings in their
    // order, each trying its strongest statistics first): one statistic recalls one coupling.
    std::vector<int> owner(top, -1);
    std::vector<char> seen;
    std::function<bool(std::size_t)> augment = [&](std::size_t i) {
      for (std::size_t r : links[i]) {
        if (seen[r]) continue;
        seen[r] = 1;
        if (owner[r] < 0 || augment(static_cast<std::size_t>(owner[r]))) {
          owner[r] = static_cast<int>(i);
          return true;
        }
      }
      return false;
    };
    for (std::size_t i = 0; i < couplings.size(); ++i) {
      seen.assign(top, 0);
      augment(i);
    }
    for (std::size_t r = 0; r < top; ++r) {
      if (owner[r] >= 0) result.recalled_by[static_cast<std::size_t>(owner[r])] = ranked[r];
    }
  }
  for (int k : result.recalled_by) {
    if (k >= 0) ++result.recalled;
  }
  result.recall = couplings.empty() ? 0.0 : static_cast<double>(result.recalled) / static_cast<double>(couplings.size());
  return result;
}

CouplingRecall parameter_forest_recall(const GroundTruth& truth, const CouplingRecallOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("coupling recall: " + why);
  if (truth.models.size() < 3) throw InputError("parameter forest recall needs at least 3 models");
  // The parameters every model has, with variance over the sample.
  std::vector<std::string> names;
  std::vector<std::vector<double>> values;
  for (const auto& [name, first] : truth.models.front().parameters) {
    std::vector<double> v;
    for (const ModelTruth& m : truth.models) {
      const auto it = m.parameters.find(name);
      if (it == m.parameters.end()) break;
      v.push_back(it->second);
    }
    if (v.size() != truth.models.size()) continue;
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= static_cast<double>(v.size());
    double ss = 0.0;
    for (double& x : v) {
      x -= mean;
      ss += x * x;
    }
    if (!(ss > 1e-18 * std::max(1.0, mean * mean))) continue;
    names.push_back(name);
    values.push_back(std::move(v));
  }
  struct Edge {
    double key;
    std::size_t a, b;
  };
  std::vector<Edge> edges;
  for (std::size_t a = 0; a < names.size(); ++a) {
    for (std::size_t b = a + 1; b < names.size(); ++b) {
      double sab = 0.0, saa = 0.0, sbb = 0.0;
      for (std::size_t m = 0; m < values[a].size(); ++m) {
        sab += values[a][m] * values[b][m];
        saa += values[a][m] * values[a][m];
        sbb += values[b][m] * values[b][m];
      }
      const double rho = sab / std::sqrt(saa * sbb);
      edges.push_back({1.0 - rho * rho, a, b});
    }
  }
  std::stable_sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.key < y.key; });
  std::vector<std::size_t> parent(names.size());
  for (std::size_t k = 0; k < parent.size(); ++k) parent[k] = k;
  const auto root = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::vector<std::pair<std::string, std::string>> forest;
  for (const Edge& e : edges) {
    const std::size_t ra = root(e.a), rb = root(e.b);
    if (ra == rb) continue;
    parent[ra] = rb;
    forest.emplace_back(names[e.a], names[e.b]);
  }
  CouplingRecall result;
  const std::size_t total = forest.size();
  const auto by_fraction = static_cast<std::size_t>(std::ceil(options.top_fraction * static_cast<double>(total)));
  const std::size_t top = std::min(total, std::max(static_cast<std::size_t>(options.min_top), by_fraction));
  result.top = static_cast<int>(top);
  result.ranked = static_cast<int>(total);
  result.couplings = static_cast<int>(truth.couplings.size());
  result.rank.assign(truth.couplings.size(), -1);
  result.recalled_by.assign(truth.couplings.size(), -1);
  for (std::size_t i = 0; i < truth.couplings.size(); ++i) {
    const Coupling& c = truth.couplings[i];
    for (std::size_t r = 0; r < total; ++r) {
      const auto& [a, b] = forest[r];
      if ((a == c.dependent && b == c.source) || (a == c.source && b == c.dependent)) {
        result.rank[i] = static_cast<int>(r);
        if (r < top) {
          result.recalled_by[i] = static_cast<int>(r);
          ++result.recalled;
        }
        break;
      }
    }
  }
  result.recall = truth.couplings.empty() ? 0.0 : static_cast<double>(result.recalled) / static_cast<double>(truth.couplings.size());
  return result;
}

CouplingRecall coupling_recall(const Collection& collection, const std::vector<Abstraction>& abstractions,
                               const HandleModel& model, const CouplingRecallOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("coupling recall: " + why);
  if (!collection.truth) throw InputError("coupling recall needs a collection with ground truth (a generated one)");
  const FamilyInfo& family = family_info(collection.truth->family);
  const bool check = options.min_witness_agreement > -1.0;
  const HandleTruthAgreement agreement = check ? handle_truth_agreement(collection, abstractions, model)
                                               : HandleTruthAgreement{};
  return coupling_recall(model, handle_truth_surfaces(collection, abstractions, model, options.min_instance_share),
                         collection.truth->couplings, family.witnesses, options, check ? &agreement : nullptr);
}

}  // namespace cohandle
