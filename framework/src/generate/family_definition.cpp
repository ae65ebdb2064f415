#include "family_definition.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include "cohandle/error.h"

namespace cohandle::generate_internal {

double ParameterReader::operator[](const std::string& name) const {
  auto it = values_.find(name);
  if (it == values_.end()) {
    throw InputError("parameter '" + name + "' of family '" + family_ + "' is missing (build_model needs all of them)");
  }
  if (!std::isfinite(it->second)) {
    throw InputError("parameter '" + name + "' of family '" + family_ + "' is not finite");
  }
  return it->second;
}

int ParameterReader::count(const std::string& name) const { return static_cast<int>(std::lround((*this)[name])); }

void add_surfaces(std::vector<std::string>& table, const std::string& part, const std::vector<std::string>& tags) {
  for (const std::string& tag : tags) table.push_back(part + ":" + tag);
}

FamilyParameter length_parameter(std::string name, double mean, double std, double min, double max, std::string doc,
                                 std::string unit) {
  return {std::move(name), mean, std, min, max, std::move(unit), std::move(doc)};
}

FamilyParameter flag_parameter(std::string name, double probability, std::string doc) {
  // For a flag the mean is the probability of 1 and the std that of a Bernoulli variable.
  return {std::move(name), probability, std::sqrt(probability * (1.0 - probability)), 0.0, 1.0, "flag", std::move(doc)};
}

FamilyParameter count_parameter(std::string name, double mean, double std, double min, double max, std::string doc) {
  return {std::move(name), mean, std, min, max, "count", std::move(doc)};
}

FamilyParameter coupled_parameter(std::string name, double min, double max, std::string doc, std::string unit) {
  return {std::move(name), 0.0, 0.0, min, max, std::move(unit), std::move(doc)};
}

ParameterWitness witness(std::string parameter, const std::vector<std::string>& parts,
                         const std::vector<std::string>& tags, std::vector<Dof> dofs, std::string doc) {
  ParameterWitness w{std::move(parameter), {}, std::move(dofs), std::move(doc)};
  for (const std::string& part : parts) {
    for (const std::string& tag : tags) w.surfaces.push_back(part + ":" + tag);
  }
  return w;
}

FamilyDefinition complete_family(FamilyDefinition family) {
  auto& parameters = family.info.parameters;
  auto index_of = [&](const std::string& name) {
    for (std::size_t i = 0; i < parameters.size(); ++i) {
      if (parameters[i].name == name) return static_cast<int>(i);
    }
    throw std::logic_error("family " + family.info.name + ": coupling names unknown parameter '" + name + "'");
  };
  std::set<std::string> dependents;
  for (const Coupling& c : family.info.couplings) {
    if (!dependents.insert(c.dependent).second) {
      throw std::logic_error("family " + family.info.name + ": two couplings for '" + c.dependent + "'");
    }
  }
  // Declaration order is sampling order, so a source must come first; then the implied
  // moments of each dependent follow from its source's.
  for (const Coupling& c : family.info.couplings) {
    const int source = index_of(c.source), dependent = index_of(c.dependent);
    if (source >= dependent) {
      throw std::logic_error("family " + family.info.name + ": '" + c.source + "' must be declared before '" +
                             c.dependent + "'");
    }
  }
  for (FamilyParameter& p : parameters) {
    for (const Coupling& c : family.info.couplings) {
      if (c.dependent != p.name) continue;
      const FamilyParameter& s = parameters[index_of(c.source)];
      p.mean = c.factor * s.mean + c.offset;
      p.std = std::sqrt(c.factor * c.factor * s.std * s.std + c.noise_std * c.noise_std);
    }
  }
  std::set<std::string> seen;
  for (const std::string& name : family.surface_names) {
    if (!seen.insert(name).second)
      throw std::logic_error("family " + family.info.name + ": surface '" + name + "' twice");
  }
  std::set<std::string> witnessed;
  for (const ParameterWitness& w : family.info.witnesses) {
    index_of(w.parameter);
    witnessed.insert(w.parameter);
    if (w.surfaces.empty() || w.dofs.empty()) {
      throw std::logic_error("family " + family.info.name + ": witness of '" + w.parameter + "' is empty");
    }
    for (const std::string& name : w.surfaces) {
      if (seen.count(name) == 0) {
        throw std::logic_error("family " + family.info.name + ": witness of '" + w.parameter + "' names unknown surface '" +
                               name + "'");
      }
    }
  }
  for (const Coupling& c : family.info.couplings) {
    for (const std::string& name : {c.source, c.dependent}) {
      if (witnessed.count(name) == 0) {
        throw std::logic_error("family " + family.info.name + ": coupled parameter '" + name + "' has no witness");
      }
    }
  }
  return family;
}

const FamilyDefinition& family_definition(const std::string& family) {
  for (const FamilyDefinition* d : {&airplane_family(), &bicycle_family(), &car_family(), &scooter_family()}) {
    if (d->info.name == family) return *d;
  }
  std::string known;
  for (const std::string& name : family_names()) known += (known.empty() ? "" : ", ") + name;
  throw InputError("unknown family '" + family + "' (known families: " + known + ")");
}

}  // namespace cohandle::generate_internal
