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
  /// "pose" holds its t and θ and lets the system set its s, r, l like any system-set handle (the
  /// mirrored wheel keeps its place and follows the edited wheel's radius); "all" holds every DOF.
  std::string anchor_holds = "pose";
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
