#pragma once
// style_transfer: a handle model whose statistics come from another collection (YK14 Eq. 6,
// Fig. 18: a model deformed toward the style of another collection).
#include <string>
#include <vector>

#include "cohandle/model/handle_model.h"

namespace cohandle {

/// How the handles of a model's own collection correspond to those of another collection.
struct StyleCorrespondence {
  /// Per handle of the own model, the handle of the other collection with the same name
  /// (the same part and surface role), or -1.
  std::vector<int> target_of;
  int matched = 0;                    ///< handles with a counterpart
  std::vector<std::string> unmatched;  ///< names of the own handles without one, in handle order
};

/// Matches the handles of `own` to those of `other` by name (Handle::name, the clusters' most
/// frequent surface name, e.g. "body:+x"). Throws InputError naming both categories and a few
/// handle names of each when no handle matches (a collection of another category: no matching
/// clusters).
COHANDLE_EXPORT StyleCorrespondence match_style_handles(const HandleModel& own, const HandleModel& other);

/// `own` with the statistics of `other`: every matched handle takes the other collection's DOF
/// statistics (mean, std, state, range) for the translation, scale, radius and length DOFs both
/// define, and the conditionals between two of those DOFs of matched handles are replaced by the
/// other collection's (remapped to `own`'s handle indices). Rotations keep `own`'s statistics and
/// conditionals: their values depend on how each collection's surface frames are set up, not on
/// its style. Statistics of unmatched handles, and conditionals involving one, stay `own`'s.
/// Instances, contacts, anchors and shape scales stay `own`'s, so the result describes `own`'s
/// models with the other collection's style. Lengths are in each model's statistics frame
/// (docs/learning.md), the same unit-diagonal frame for both collections.
///
/// With `standing_of` a shape index (>= 0), the transferred statistics keep that model's
/// standing in its own collection (docs/applications.md, "style-transfer"): a DOF's target mean
/// becomes μ_other + (σ_other / σ_own)(x − μ_own), x the model's value (its instances' mean; the
/// plain μ_other where the model has no instance or σ_own is 0), and a transferred conditional
/// whose pair `own` also relates is offset by the model's residual from `own`'s line for that
/// pair and keeps the larger of the two residual spreads. Transferring a collection onto itself
/// then changes nothing. With -1 (YK14 Eq. 6 as written) every DOF is drawn toward `other`'s
/// most likely configuration.
COHANDLE_EXPORT HandleModel transfer_statistics(const HandleModel& own, const HandleModel& other,
                                                const StyleCorrespondence& correspondence, int standing_of = -1);

}  // namespace cohandle
