#pragma once
// Edit: what a user asks; EditPlan: what propagation decided, per handle, and why
// (YK14 §4.4).
#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "cohandle/model/handle_model.h"

namespace cohandle {

/// A DOF target: absolute value; relative to the current value when `relative` (then `value`
/// is a fraction, 0.2 meaning +20%); a signed offset added to the current value when `offset`.
/// At most one of `relative` and `offset` is set. Units: those of the DOF (degrees for
/// rotations, unit-diagonal box for lengths).
struct DofTarget {
  Dof dof = Dof::Tx;
  double value = 0.0;
  bool relative = false;
  bool offset = false;
};

/// A free-form edit (YK14 §6): a polyline drawn in an orthographic view of the handle that its
/// outline in that view must follow (docs/deformation.md, "Silhouette edits"). Coordinates are
/// in the shape's normalised frame (x left, y up, z forward; bounding-box diagonal 1).
struct Silhouette {
  /// "side" (the view's plane is (u, v) = (z, y)), "top" ((z, x)) or "front" ((x, y)).
  std::string view = "side";
  /// "model": points are (u, v) coordinates of the normalised frame; "handle": u is the fraction
  /// of the handle surface's extent along u (0 at its smallest u, 1 at its largest) and v the
  /// offset from the surface's current outline along v, in units of that extent.
  std::string space = "handle";
  /// Which boundary of the surface's outline moves: "upper" (largest v at each u) or "lower".
  std::string outline = "upper";
  /// "stay": the opposite boundary of the outline keeps its place and the vertices between the
  /// two follow in proportion; "follow": every vertex of the surface moves with the outline.
  std::string far_side = "stay";
  /// The polyline, u strictly increasing, at least two points, all finite.
  std::vector<std::array<double, 2>> points;
};

struct Edit {
  std::string shape_id;
  std::string handle;  ///< handle name, or a glob (`*`, `?`, `[...]`) matched against Handle::name
  std::vector<DofTarget> targets;
  /// A free-form edit of the handle's surface; an edit has targets, a silhouette, or both.
  std::optional<Silhouette> silhouette;
};

/// user-edited, anchored (held fixed while the user edits), system-set (values chosen by the
/// propagator), untouched (free: left as it is).
enum class HandleRole { UserEdited, Anchored, SystemSet, Untouched };

COHANDLE_EXPORT std::string to_string(HandleRole role);
COHANDLE_EXPORT HandleRole handle_role_from_string(const std::string& name);

/// One objective term that acts on a handle's value: its readable label and how far the
/// configuration is from it before and after the solve (residual = Σ c x − target, in the
/// units of the dependent DOF; z = residual / sigma).
struct TermProvenance {
  std::string kind;   ///< "conditional", "marginal" or "proximity"
  std::string label;  ///< e.g. "P(wheel-front-right:radial r | wheel-front-left:radial r)"
  int conditional = -1;  ///< index into HandleModel::conditionals, or -1
  double weight = 0.0;
  double sigma = 0.0;
  double residual_before = 0.0;
  double residual_after = 0.0;
};

struct PlannedHandle {
  int handle = -1;
  HandleRole role = HandleRole::Untouched;
  std::map<std::string, double> values;  ///< DOF name -> value after propagation (all its DOFs on the model)
  std::string reason;                    ///< why it has its role, in words
  std::string name;                      ///< Handle::name
  std::map<std::string, double> before;  ///< DOF name -> value before the edit
  /// System-set handles: the terms of the problem that involve each of its variables,
  /// keyed by DOF name. Empty for the other roles.
  std::map<std::string, std::vector<TermProvenance>> provenance;
};

/// A pairwise conditional (YK14 Eq. 3) that a configuration violates: the dependent DOF is
/// more than the threshold number of residual standard deviations away from its conditional
/// expectation given the source DOF (YK14 §4.4 "soft constraints").
struct SoftConstraintViolation {
  int conditional = -1;  ///< index into HandleModel::conditionals
  std::string label;     ///< "P(dependent dof | source dof)" with handle names
  int dependent_handle = -1;
  Dof dependent_dof = Dof::Tx;
  int source_handle = -1;
  Dof source_dof = Dof::Tx;
  double value = 0.0;     ///< x_dep in the configuration
  double expected = 0.0;  ///< E[dep | src = x_src]
  double z = 0.0;         ///< (value − expected) / residual_std
  /// In an edit plan: one of its two handles is untouched, i.e. keeps its value in the plan and
  /// is left to the deformation (which moves it with its segment), so the violation may be
  /// one of the handle configuration only.
  bool untouched = false;
};

/// One user value as resolved against the model: what was asked and what it became.
struct ResolvedDofValue {
  int edit = -1;  ///< index of the edit in its task
  int handle = -1;
  std::string handle_name;
  Dof dof = Dof::Tx;
  std::string requested;  ///< as given: "0.3", "+20%", "-0.05"
  double before = 0.0;    ///< the DOF's value on the model before the task
  double value = 0.0;     ///< the value the handle is set to
  bool beyond_range = false;  ///< outside [range_min, range_max] (±range_sigmas σ) of the collection
};

/// A free-form edit as the plan records it: the handle it reshapes (user-edited in the plan) and
/// the silhouette the deformation applies to its surface after the DOF changes.
struct SilhouetteEdit {
  int edit = -1;  ///< index of the edit in its task
  int handle = -1;
  std::string handle_name;
  Silhouette silhouette;
};

struct EditPlan {
  std::string shape_id;
  std::vector<PlannedHandle> handles;  ///< every handle present on the model, in handle order
  bool converged = false;
  int iterations = 0;
  double objective = 0.0;  ///< after the solve
  std::string message;     ///< what the solver said
  int task = -1;           ///< index of the task in the pipeline
  std::string kind;        ///< "edit" (YK14 Eq. 4) or "alter" (Eq. 6)
  std::string constraints; ///< off | on | ranges
  std::string plugin;      ///< the propagate stage that solved it
  std::string status;      ///< PropagationSolution::status
  double objective_before = 0.0;
  double seconds = 0.0;    ///< the solve
  std::vector<ResolvedDofValue> user_values;
  std::vector<SilhouetteEdit> silhouettes;  ///< free-form edits, in edit order
  std::vector<std::string> notes;  ///< things the user is told: overridden edits, values beyond range, dropped anchors
  double soft_sigmas = 0.0;        ///< the threshold of the soft-constraint reports
  std::vector<SoftConstraintViolation> violations_before;
  std::vector<SoftConstraintViolation> violations_after;
  int variables = 0;  ///< of the problem, free and fixed
  int terms = 0;
};

COHANDLE_EXPORT void to_json(nlohmann::json& j, const DofTarget& t);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, DofTarget& t);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Silhouette& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Silhouette& s);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const SilhouetteEdit& s);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, SilhouetteEdit& s);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const Edit& e);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, Edit& e);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const TermProvenance& t);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, TermProvenance& t);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const PlannedHandle& p);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, PlannedHandle& p);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const SoftConstraintViolation& v);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, SoftConstraintViolation& v);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const ResolvedDofValue& v);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, ResolvedDofValue& v);
COHANDLE_EXPORT void to_json(nlohmann::json& j, const EditPlan& p);
COHANDLE_EXPORT void from_json(const nlohmann::json& j, EditPlan& p);

}  // namespace cohandle
