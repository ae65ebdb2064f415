// A handle model with another collection's statistics, for style transfer (YK14 Eq. 6).
#include "cohandle/propagate/style_transfer.h"

#include <algorithm>
#include <array>
#include <map>

#include "cohandle/error.h"
#include "cohandle/propagate/handle_configuration.h"

namespace cohandle {

namespace {

std::string first_names(const HandleModel& model, std::size_t at_most) {
  std::vector<std::string> names;
  for (const Handle& h : model.handles) {
    if (std::find(names.begin(), names.end(), h.name) == names.end()) names.push_back(h.name);
  }
  std::sort(names.begin(), names.end());
  std::string text;
  for (std::size_t i = 0; i < names.size() && i < at_most; ++i) text += (text.empty() ? "" : ", ") + names[i];
  if (names.size() > at_most) text += ", ...";
  return text.empty() ? "none" : text;
}

// Angles measure how a collection's surface frames are set up (a convention of its abstraction:
// one collection's +x face may be rotated by +90 degrees where another's is by -90), not its style.
bool is_rotation(Dof d) { return d == Dof::Rx || d == Dof::Ry || d == Dof::Rz; }

}  // namespace

StyleCorrespondence match_style_handles(const HandleModel& own, const HandleModel& other) {
  // Names may repeat (two clusters of one surface name): the first of each name is its counterpart.
  std::map<std::string, int> by_name;
  for (std::size_t h = 0; h < other.handles.size(); ++h) by_name.emplace(other.handles[h].name, static_cast<int>(h));
  StyleCorrespondence c;
  c.target_of.assign(own.handles.size(), -1);
  std::map<std::string, bool> used;
  for (std::size_t h = 0; h < own.handles.size(); ++h) {
    const std::string& name = own.handles[h].name;
    auto it = by_name.find(name);
    if (it == by_name.end() || used[name]) {
      c.unmatched.push_back(name);
      continue;
    }
    used[name] = true;
    c.target_of[h] = it->second;
    ++c.matched;
  }
  if (c.matched == 0) {
    throw InputError("no handle of the target collection (category '" + other.category + "': " + first_names(other, 6) +
                     ") matches a handle of this collection (category '" + own.category + "': " + first_names(own, 6) +
                     "); style transfer needs a collection of the same category, whose clusters carry the same "
                     "part and surface names");
  }
  return c;
}

HandleModel transfer_statistics(const HandleModel& own, const HandleModel& other, const StyleCorrespondence& correspondence,
                                int standing_of) {
  if (correspondence.target_of.size() != own.handles.size()) {
    throw InputError("style transfer: the correspondence does not match the handle model");
  }
  HandleModel out = own;
  // The model's own DOF values (per handle, the mean over its instances), for its standing.
  const HandleConfiguration value =
      standing_of >= 0 ? handle_configuration(own, standing_of) : HandleConfiguration(own.handles.size());
  std::vector<int> own_of(other.handles.size(), -1);
  for (std::size_t h = 0; h < own.handles.size(); ++h) {
    const int t = correspondence.target_of[h];
    if (t < 0) continue;
    own_of[static_cast<std::size_t>(t)] = static_cast<int>(h);
    for (DofStatistics& d : out.handles[h].dofs) {
      if (is_rotation(d.dof)) continue;
      for (const DofStatistics& o : other.handles[static_cast<std::size_t>(t)].dofs) {
        if (o.dof != d.dof) continue;
        const DofStatistics mine = d;
        d = o;
        const auto x = value[h].find(d.dof);
        if (x == value[h].end() || !(mine.std > 0)) continue;
        // The same standing (z-score) in the other collection; the range moves with the mean.
        const double shift = o.std / mine.std * (x->second - mine.mean);
        d.mean += shift;
        d.range_min += shift;
        d.range_max += shift;
      }
    }
  }
  auto matched = [&](int h) { return correspondence.target_of[static_cast<std::size_t>(h)] >= 0; };
  // The own collection's conditionals by pair: a relation that the other sample holds exactly may
  // hold only loosely in the own one, which the restyled model comes from, so a transferred
  // conditional keeps the larger of the two residual spreads.
  std::map<std::array<int, 4>, const Conditional*> own_pair;
  for (const Conditional& c : own.conditionals) {
    own_pair[{c.dependent_handle, static_cast<int>(c.dependent_dof), c.source_handle, static_cast<int>(c.source_dof)}] = &c;
  }
  std::vector<Conditional> conditionals;
  for (const Conditional& c : other.conditionals) {
    const int dependent = own_of[static_cast<std::size_t>(c.dependent_handle)];
    const int source = own_of[static_cast<std::size_t>(c.source_handle)];
    if (dependent < 0 || source < 0 || is_rotation(c.dependent_dof) || is_rotation(c.source_dof)) continue;
    Conditional mapped = c;
    mapped.dependent_handle = dependent;
    mapped.source_handle = source;
    const auto mine = own_pair.find({dependent, static_cast<int>(c.dependent_dof), source, static_cast<int>(c.source_dof)});
    if (mine != own_pair.end()) mapped.residual_std = std::max(mapped.residual_std, mine->second->residual_std);
    conditionals.push_back(mapped);
  }
  for (const Conditional& c : own.conditionals) {
    if (!matched(c.dependent_handle) || !matched(c.source_handle) || is_rotation(c.dependent_dof) ||
        is_rotation(c.source_dof)) {
      conditionals.push_back(c);
    }
  }
  if (standing_of >= 0) {
    // The model lies on every line it is held to: a conditional carries changes of its source
    // to its dependent, and what moves the model is its standing in the other collection.
    for (Conditional& c : conditionals) {
      const auto& dv = value[static_cast<std::size_t>(c.dependent_handle)];
      const auto& sv = value[static_cast<std::size_t>(c.source_handle)];
      const auto xd = dv.find(c.dependent_dof), xs = sv.find(c.source_dof);
      if (xd == dv.end() || xs == sv.end()) continue;
      c.mean_dependent = xd->second + c.slope * (c.mean_source - xs->second);
    }
  }
  out.conditionals = conditionals;
  // The significance lists index the old conditionals; they describe `own`, not the transfer.
  out.significant.clear();
  out.identities.clear();
  return out;
}

}  // namespace cohandle
