// Soft constraints (YK14 §4.4): z-scores of the Eq. 3 conditionals in a configuration.
#include "cohandle/propagate/soft_constraints.h"

#include <algorithm>
#include <cmath>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"

namespace cohandle {

double conditional_z(const Conditional& c, const HandleConfiguration& configuration, double min_sigma, bool* defined,
                     double* expected) {
  *defined = false;
  if (c.dependent_handle < 0 || c.source_handle < 0 ||
      static_cast<std::size_t>(std::max(c.dependent_handle, c.source_handle)) >= configuration.size()) {
    return 0.0;
  }
  const auto& dep = configuration[static_cast<std::size_t>(c.dependent_handle)];
  const auto& src = configuration[static_cast<std::size_t>(c.source_handle)];
  const auto d = dep.find(c.dependent_dof);
  const auto s = src.find(c.source_dof);
  if (d == dep.end() || s == src.end()) return 0.0;
  *defined = true;
  const double e = c.mean_dependent + c.slope * (s->second - c.mean_source);  // YK14 Eq. 3, conditional mean
  if (expected) *expected = e;
  return (d->second - e) / std::max(c.residual_std, min_sigma);
}

std::string conditional_label(const HandleModel& model, const Conditional& c) {
  auto name = [&](int h) {
    return h >= 0 && static_cast<std::size_t>(h) < model.handles.size() ? model.handles[static_cast<std::size_t>(h)].name
                                                                         : "handle " + std::to_string(h);
  };
  return "P(" + name(c.dependent_handle) + " " + to_string(c.dependent_dof) + " | " + name(c.source_handle) + " " +
         to_string(c.source_dof) + ")";
}

std::vector<SoftConstraintViolation> soft_constraint_violations(const HandleModel& model,
                                                                const HandleConfiguration& configuration,
                                                                double sigmas, double min_sigma) {
  if (configuration.size() != model.handles.size()) {
    throw InputError("soft constraints: the configuration has " + std::to_string(configuration.size()) +
                     " handles, the model " + std::to_string(model.handles.size()));
  }
  if (!(sigmas > 0)) throw InputError("soft constraints: the threshold is " + format_number(sigmas) + ", must be > 0");
  std::vector<SoftConstraintViolation> out;
  for (std::size_t i = 0; i < model.conditionals.size(); ++i) {
    const Conditional& c = model.conditionals[i];
    bool defined = false;
    double expected = 0;
    const double z = conditional_z(c, configuration, min_sigma, &defined, &expected);
    if (!defined || !(std::abs(z) > sigmas)) continue;
    SoftConstraintViolation v;
    v.conditional = static_cast<int>(i);
    v.label = conditional_label(model, c);
    v.dependent_handle = c.dependent_handle;
    v.dependent_dof = c.dependent_dof;
    v.source_handle = c.source_handle;
    v.source_dof = c.source_dof;
    v.value = configuration[static_cast<std::size_t>(c.dependent_handle)].at(c.dependent_dof);
    v.expected = expected;
    v.z = z;
    out.push_back(v);
  }
  return out;
}

}  // namespace cohandle
