// Names of the data model's enumerations, as written in JSON and YAML.
#include <array>
#include <utility>

#include "cohandle/error.h"
#include "cohandle/model/edit.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/surface.h"

namespace cohandle {

namespace {

template <class E, std::size_t N>
std::string name_of(E value, const std::array<std::pair<E, const char*>, N>& table) {
  for (const auto& [v, name] : table) {
    if (v == value) return name;
  }
  return "unknown";
}

template <class E, std::size_t N>
E value_of(const std::string& name, const std::array<std::pair<E, const char*>, N>& table, const char* what) {
  std::string known;
  for (const auto& [v, n] : table) {
    if (name == n) return v;
    known += known.empty() ? n : std::string(", ") + n;
  }
  throw InputError("unknown " + std::string(what) + " '" + name + "'; expected one of: " + known);
}

const std::array<std::pair<SurfaceFamily, const char*>, 4> kFamilies{{{SurfaceFamily::Plane, "plane"},
                                                                      {SurfaceFamily::Sphere, "sphere"},
                                                                      {SurfaceFamily::Cylinder, "cylinder"},
                                                                      {SurfaceFamily::FreeForm, "free-form"}}};

const std::array<std::pair<Dof, const char*>, kDofCount> kDofs{{{Dof::Tx, "tx"},
                                                                {Dof::Ty, "ty"},
                                                                {Dof::Tz, "tz"},
                                                                {Dof::Rx, "rx"},
                                                                {Dof::Ry, "ry"},
                                                                {Dof::Rz, "rz"},
                                                                {Dof::Sx, "sx"},
                                                                {Dof::Sy, "sy"},
                                                                {Dof::Sz, "sz"},
                                                                {Dof::R, "r"},
                                                                {Dof::L, "l"}}};

const std::array<std::pair<DofState, const char*>, 3> kDofStates{
    {{DofState::Free, "free"}, {DofState::Fixed, "fixed"}, {DofState::Ranged, "ranged"}}};

const std::array<std::pair<HandleRole, const char*>, 4> kRoles{{{HandleRole::UserEdited, "user-edited"},
                                                                {HandleRole::Anchored, "anchored"},
                                                                {HandleRole::SystemSet, "system-set"},
                                                                {HandleRole::Untouched, "untouched"}}};

}  // namespace

std::string to_string(SurfaceFamily family) { return name_of(family, kFamilies); }
SurfaceFamily surface_family_from_string(const std::string& name) {
  return value_of(name, kFamilies, "surface family");
}
std::string to_string(Dof dof) { return name_of(dof, kDofs); }
Dof dof_from_string(const std::string& name) { return value_of(name, kDofs, "degree of freedom"); }
std::string to_string(DofState state) { return name_of(state, kDofStates); }
DofState dof_state_from_string(const std::string& name) { return value_of(name, kDofStates, "DOF state"); }
std::string to_string(HandleRole role) { return name_of(role, kRoles); }
HandleRole handle_role_from_string(const std::string& name) { return value_of(name, kRoles, "handle role"); }

}  // namespace cohandle
