#pragma once
// HandleModel: what is learned from a collection (YK14 §4.3-4.4).
#include <map>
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

/// Statistics of one DOF over a handle's instances. Angles are in degrees, lengths in units of
/// the unit-diagonal box.
struct DofStatistics {
  Dof dof = Dof::Tx;
  DofState state = DofState::Free;
  double mean = 0.0;
  double std = 0.0;        ///< sample std (n - 1); 0 for a single observation
  double min = 0.0;        ///< observed range in the collection
  double max = 0.0;
  double range_min = 0.0;  ///< admissible range of a ranged DOF: mean -/+ range_sigmas * std
  double range_max = 0.0;
  double threshold = 0.0;  ///< the std below which the DOF is fixed
  int count = 0;           ///< instances on which the DOF is defined
};

/// One surface of one model that realises a handle.
struct HandleInstance {
  int shape = -1;  ///< index into Collection::shapes
  std::string shape_id;
  int segment = -1;                ///< index into Abstraction::segments
  int surface = -1;                ///< index into SegmentAbstraction::surfaces
  std::map<Dof, double> values;    ///< the DOFs defined on this surface (see docs/learning.md)
};

/// Handle names are unique (docs/learning.md): when several clusters share their surfaces' most
/// frequent name `base`, the one with most instances is `base` and the k-th (k >= 2) is
/// "<base>#k". The numbered name of `base`.
COHANDLE_EXPORT std::string numbered_handle_name(const std::string& base, int k);
/// The `base` of a numbered handle name ("wing-left:+x" for "wing-left:+x#2"), or "" when `name`
/// is not one (a `#` in the segment part, "body#2:+x", numbers a piece, not a handle).
COHANDLE_EXPORT std::string numbered_handle_base(const std::string& name);

struct Handle {
  int cluster = -1;
  std::string name;  ///< the cluster's surfaces' most frequent name, e.g. "wheel-front-left:radial"; unique
  SurfaceFamily family = SurfaceFamily::FreeForm;
  double p_plane = 0.0;     ///< YK14 §4.3 family probabilities P_p, P_s, P_c
  double p_sphere = 0.0;
  double p_cylinder = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< mean of the instances' centroids
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    ///< normalised mean outward normal (0 if they cancel)
  int symmetric_pair = -1;  ///< handle index of its mirror image, or -1
  std::vector<DofStatistics> dofs;  ///< only DOFs defined on at least one instance, in Dof order
  std::vector<HandleInstance> instances;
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
  int count = 0;  ///< models in which both handles occur
  /// In every one of those models, both handles' instances lie on one and the same segment: a
  /// relation within one part.
  bool same_segment = false;
  /// In every one of those models, both handles' instances are surfaces of one and the same
  /// primitive: one connected piece of that segment's abstraction volume (a segment abstracted by
  /// a primitive per piece has several).
  bool same_primitive = false;
};

/// Handles whose surfaces touch in at least one model (YK14 Fig. 10a).
struct ContactEdge {
  int a = -1;  ///< handle indices, a < b
  int b = -1;
  int count = 0;              ///< models in which they touch
  bool same_segment = false;  ///< they touch within one segment in at least one model
};

struct HandleModel {
  std::string category;
  std::vector<Handle> handles;
  std::vector<Conditional> conditionals;  ///< strongest first (smallest 1 - rho^2)
  std::vector<ContactEdge> contacts;
  std::vector<int> anchors;  ///< per handle, the handle kept fixed while it is edited; -1 if none
  /// The most significant statistics (YK14 Fig. 14), strongest first: indices into `conditionals`
  /// of the edges of the relation forest (relation_forest in cohandle/learn/conditionals.h) that
  /// link two different quantities, i.e. with 1 - rho^2 above the identity tolerance. With
  /// LearnOptions::placements_last the relations with a centre DOF (with only
  /// cross_axis_placements_last, the cross-axis placements between parts) follow the other
  /// relations (each group strongest first).
  std::vector<int> significant;
  /// Indices into `conditionals` of the forest edges that only say two DOFs measure one quantity
  /// (1 - rho^2 at or below the identity tolerance: the four wheels' radii, a box's faces' spans).
  std::vector<int> identities;
  /// Per shape (collection order), the factor from the shape's normalised frame to the frame the
  /// length DOFs (t, s, r, l) of HandleInstance::values and of the statistics are expressed in:
  /// shape scale / mean shape scale with `statistics_frame: collection`, 1 with `unit`.
  std::vector<double> shape_scale;
  /// Per shape, the normalised-frame height that the vertical translation ty is measured from:
  /// the model's lowest point with `translation_origin: floor`, 0 (the frame's origin) with
  /// `center` or when empty. A surface at normalised height y has ty = (y − floor) · shape_scale.
  std::vector<double> shape_floor;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const DofStatistics& d);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, DofStatistics& d);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const HandleInstance& h);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, HandleInstance& h);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Handle& h);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Handle& h);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Conditional& c);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Conditional& c);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const ContactEdge& e);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, ContactEdge& e);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const HandleModel& m);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, HandleModel& m);

}  // namespace cohandle
