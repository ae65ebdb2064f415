// An edit plan's constrained handles as deformer motions.
#include "cohandle/propagate/handle_motions.h"

#include <algorithm>

namespace cohandle {

std::vector<HandleMotion> handle_motions(const EditPlan& plan) {
  auto motion = [&plan](const PlannedHandle& p) {
    HandleMotion m;
    m.handle = p.handle;
    m.role = p.role;
    for (const auto& [dof, v] : p.before) m.before[dof_from_string(dof)] = v;
    for (const auto& [dof, v] : p.values) m.after[dof_from_string(dof)] = v;
    if (p.role == HandleRole::UserEdited) {
      for (const SilhouetteEdit& s : plan.silhouettes) {
        if (s.handle == p.handle) m.silhouettes.push_back(s.silhouette);
      }
    }
    return m;
  };
  std::vector<HandleMotion> out;
  for (HandleRole role : {HandleRole::SystemSet, HandleRole::Anchored}) {
    for (const PlannedHandle& p : plan.handles) {
      if (p.role == role) out.push_back(motion(p));
    }
  }
  std::vector<int> user_order;
  for (const ResolvedDofValue& u : plan.user_values) {
    if (std::find(user_order.begin(), user_order.end(), u.handle) == user_order.end()) user_order.push_back(u.handle);
  }
  for (const PlannedHandle& p : plan.handles) {
    if (p.role == HandleRole::UserEdited && std::find(user_order.begin(), user_order.end(), p.handle) == user_order.end()) {
      user_order.push_back(p.handle);
    }
  }
  for (int h : user_order) {
    for (const PlannedHandle& p : plan.handles) {
      if (p.handle == h && p.role == HandleRole::UserEdited) out.push_back(motion(p));
    }
  }
  return out;
}

}  // namespace cohandle
