// The DOF values of every handle on one model.
#include "cohandle/propagate/handle_configuration.h"

#include <array>

#include "cohandle/error.h"
#include "cohandle/params/resolve_params.h"

namespace cohandle {

HandleConfiguration handle_configuration(const HandleModel& model, int shape) {
  HandleConfiguration configuration(model.handles.size());
  for (std::size_t h = 0; h < model.handles.size(); ++h) {
    // Summed in instance order, as learn's per-model means (conditionals.cpp) are.
    std::array<double, kDofCount> sum{};
    std::array<int, kDofCount> count{};
    for (const HandleInstance& inst : model.handles[h].instances) {
      if (inst.shape != shape) continue;
      for (const auto& [dof, v] : inst.values) {
        sum[static_cast<std::size_t>(dof)] += v;
        ++count[static_cast<std::size_t>(dof)];
      }
    }
    for (int k = 0; k < kDofCount; ++k) {
      if (count[static_cast<std::size_t>(k)] > 0) {
        configuration[h][static_cast<Dof>(k)] = sum[static_cast<std::size_t>(k)] / count[static_cast<std::size_t>(k)];
      }
    }
  }
  return configuration;
}

int shape_index(const std::vector<std::string>& shape_ids, const std::string& shape_id) {
  for (std::size_t i = 0; i < shape_ids.size(); ++i) {
    if (shape_ids[i] == shape_id) return static_cast<int>(i);
  }
  std::string first;
  for (std::size_t i = 0; i < shape_ids.size() && i < 5; ++i) first += (first.empty() ? "" : ", ") + shape_ids[i];
  if (shape_ids.size() > 5) first += ", ...";
  throw InputError("model '" + shape_id + "' is not in the collection" + did_you_mean(shape_id, shape_ids) +
                   "; its " + std::to_string(shape_ids.size()) + " models are " + (first.empty() ? "none" : first));
}

}  // namespace cohandle
