#pragma once
// PropagationOptions: the core options of edits and constraint propagation (the pipeline's
// `stages.propagation` block; docs/propagation.md).
#include <string>

#include <nlohmann/json.hpp>

#include "cohandle/params/param_schema.h"

namespace cohandle {

/// YK14 §4.3: how the learned DOF states act on edits.
enum class ConstraintsMode {
  Off,    ///< every DOF manipulable, states ignored
  On,     ///< fixed DOFs refused; ranged DOFs only within their range (YK14's default)
  Ranges  ///< every DOF manipulable; values beyond the ±range_sigmas σ range accepted and reported
};

COHANDLE_EXPORT std::string to_string(ConstraintsMode mode);
/// Throws InputError for a name other than off, on, ranges.
COHANDLE_EXPORT ConstraintsMode constraints_mode_from_string(const std::string& name);

struct PropagationOptions {
  ConstraintsMode constraints = ConstraintsMode::On;
  /// A conditional is reported as a violated soft constraint when |z| exceeds this many residual
  /// standard deviations; > 0. 3 by default: the ±3σ of YK14's range bars, and with a few
  /// hundred conditionals a 2σ threshold would flag several on the collection's own models.
  double soft_sigmas = 3.0;
  /// YK14 Eq. 6: weight of the free-form proximity term against the statistics; >= 0.
  double lambda = 1.0;
  /// Floor on σ (residual std of a conditional, std of a DOF) in weights and z-scores, so that a
  /// perfectly correlated pair does not get an infinite weight; > 0, in the DOF's units.
  double min_sigma = 1e-6;
  /// What an anchor holds (YK14 §4.4: "kept fixed to prevent rigid body transformations"):
  /// "place" (default) holds tx, tz and θ and lets the system set its height ty (above the floor,
  /// LearnOptions::translation_origin; y is up) and its s, r, l like any system-set handle's (the
  /// mirrored wheel keeps its place, follows the edited wheel's radius and rises with it); "pose"
  /// also holds ty; "all" holds every DOF.
  std::string anchor_holds = "place";
  /// Which DOFs of a user-edited handle are fixed: "user-dofs" (default), those the edit sets,
  /// the others set by the statistics like a system-set handle's (a wheel whose radius grows
  /// rises so as to stay on the ground); "all", every DOF, the others at their current values.
  std::string edited_handle = "user-dofs";
  /// What a conditional term of an edit (Eq. 4) pulls its dependent DOF to:
  /// - "mean": YK14's conditional mean μ_dep + slope (x_src − μ_src). It also pulls every
  ///   system-set DOF from the model's own value to the collection's regression line whether or not
  ///   its source moved, so an edit of a wheel moves the body by the body's own deviation;
  /// - "change": the model's own value moved by the slope times its source's change,
  ///   Δx_dep = slope · Δx_src, so that a DOF whose sources did not move keeps its value;
  /// - "edit-mean" (default): the conditional mean for the conditionals of a DOF the edit sets
  ///   (what the edit is directly coupled to goes where the statistics expect it given the new
  ///   value), the change for the others (what they reach keeps the model's own deviations).
  /// Style transfer and alteration (Eq. 6) always use the mean.
  std::string targets = "edit-mean";
  /// Weight of a term |x − x₀| / σ holding each system-set DOF at its value before the edit,
  /// relative to the DOF's marginal 1/σ; >= 0. Eq. 4 alone leaves DOFs that no edit reaches (a
  /// mirrored pair linked only to each other) free to slide to any vertex of the L1 problem; a small
  /// weight keeps them where they are and never outweighs a conditional (whose weight is 1/σ of its
  /// residual, far above this). 0: YK14's Eq. 4 alone.
  double stay = 1e-3;
  /// How handles the breadth-first search from the edit does not reach are entered
  /// (select_edit_roles): "correlated" (default), the one with the strongest conditional to the
  /// edited, then to the other constrained handles first; "random", YK14 §4.4's random handle of
  /// each segment without edits.
  std::string entry = "correlated";
  /// Seed of the random entry handle of segments without edits (YK14 §4.4); -1: the pipeline's seed.
  long long seed = -1;

  /// False with a message naming the option, its value and the bound when an option is out of range.
  COHANDLE_EXPORT bool is_valid(std::string* why) const;
};

/// The schema of `stages.propagation` (keys: the field names above).
COHANDLE_EXPORT ParamSchema propagation_options_schema();

/// Reads validated options (every key present, as resolve_params returns them).
COHANDLE_EXPORT PropagationOptions propagation_options_from_json(const nlohmann::json& j);

}  // namespace cohandle
