#pragma once
// Degrees of freedom of handles and their statistics over a collection (YK14 §4.3).
#include <map>
#include <vector>

#include "cohandle/learn/learn_handles.h"

namespace cohandle {

/// Folds an axial angle (degrees; a PCA axis and its negation are the same) into (-90, 90].
COHANDLE_EXPORT double fold_axial_angle(double degrees);

/// The DOF values of one surface: t = mean of the samples (the centroid when there are none);
/// θ_x, θ_y, θ_z = the angle of e1 projected to the yz, zx and xy plane (atan2(e1z, e1y),
/// atan2(e1x, e1z), atan2(e1y, e1x), folded), left out when the projection is shorter than 0.2
/// or e1 is undefined (λ2 >= 0.95 λ1, or fewer than 3 samples); s = span of the samples along
/// x, y, z; r and l of a cylinder, r of a sphere, from the parameters.
COHANDLE_EXPORT std::map<Dof, double> surface_dof_values(const Surface& surface);

/// Statistics of `values` (>= 1 entries, finite). Rotation DOFs are axial: the mean is the
/// circular mean of the doubled angles, folded, and `values` are rewritten in place to lie within
/// 90° of it so that std, min, max and later correlations do not see the ±90° seam. State per
/// options.dof_mode, fixed when std < threshold (zero variance is always below it).
COHANDLE_EXPORT DofStatistics dof_statistics(Dof dof, std::vector<double>& values, double threshold,
                                             const LearnOptions& options);

/// Fills `handle.dofs` from `handle.instances` (rotation values are unwrapped in place).
/// Thresholds: translation_std; rotation_std_deg; scale_std times the largest span of the
/// handle's instances along any axis for s; scale_std times the largest observed r or l for those.
COHANDLE_EXPORT void compute_handle_dofs(Handle& handle, const LearnOptions& options);

}  // namespace cohandle
