#pragma once
// HandleModel: what is learned from a collection (YK14 §4.3-4.4).
#include <string>
#include <vector>

#include "cohandle/model/surface.h"

namespace cohandle {

/// The degrees of freedom of a handle (YK14 §4.4): translation t (3), rotation theta (3),
/// scale s (3), radius r, length l.
enum class Dof { Tx, Ty, Tz, Rx, Ry, Rz, Sx, Sy, Sz, R, L };
constexpr int kDofCount = 11;

COHANDLE_EXPORT std::string to_string(Dof dof);
/// Throws InputError for an unknown name ("tx", ..., "r", "l").
COHANDLE_EXPORT Dof dof_from_string(const std::string& name);

enum class DofState { Free, Fixed, Ranged };

COHANDLE_EXPORT std::string to_string(DofState state);
COHANDLE_EXPORT DofState dof_state_from_string(const std::string& name);

struct DofStatistics {
  Dof dof = Dof::Tx;
  DofState state = DofState::Free;
  double mean = 0.0;
  double std = 0.0;
  double min = 0.0;  ///< observed range in the collection
  double max = 0.0;
};

struct Handle {
  int cluster = -1;
  std::string name;  ///< the cluster's surfaces' common name, e.g. "wheel-front-left:radial"
  SurfaceFamily family = SurfaceFamily::FreeForm;
  std::vector<DofStatistics> dofs;
};

/// Conditional Gaussian of one handle's DOF given another's (YK14 §4.4):
/// E[dependent | source = x] = mean_dependent + slope * (x - mean_source), with residual std.
struct Conditional {
  int dependent_handle = -1;
  Dof dependent_dof = Dof::Tx;
  int source_handle = -1;
  Dof source_dof = Dof::Tx;
  double mean_dependent = 0.0;
  double mean_source = 0.0;
  double slope = 0.0;
  double residual_std = 0.0;
  double correlation = 0.0;
};

struct ContactEdge {
  int a = -1;  ///< handle indices
  int b = -1;
};

struct HandleModel {
  std::string category;
  std::vector<Handle> handles;
  std::vector<Conditional> conditionals;
  std::vector<ContactEdge> contacts;
  std::vector<int> anchors;  ///< handle indices that stay put by default
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const DofStatistics& d);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, DofStatistics& d);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Handle& h);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Handle& h);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Conditional& c);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Conditional& c);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const ContactEdge& e);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, ContactEdge& e);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const HandleModel& m);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, HandleModel& m);

}  // namespace cohandle
