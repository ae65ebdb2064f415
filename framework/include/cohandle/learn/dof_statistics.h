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
/// or e1 is undefined (λ2 >= 0.95 λ1); s = span of the samples along x, y, z; r and l of a
/// cylinder, r of a sphere, from the parameters. e1 is the first principal axis of the area
/// measure of the surface's faces in `volume` when it is given and they have positive area
/// (exact, free of sampling noise), else of the samples (none with fewer than 3).
COHANDLE_EXPORT std::map<Dof, double> surface_dof_values(const Surface& surface, const Mesh* volume = nullptr);

/// λ2/λ1 of the covariance used for θ: 1 for a disc, a square or a cylinder's side, where e1 is
/// any in-plane direction; 0 when undefined (fewer than 3 samples and no faces, no spread).
COHANDLE_EXPORT double in_plane_isotropy(const Surface& surface, const Mesh* volume = nullptr);

/// Noise (sampling, tessellation) makes e1 of a round surface look defined on some models; a
/// handle whose surfaces have a median in_plane_isotropy >= this has no θ DOFs.
constexpr double kRoundHandleIsotropy = 0.8;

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
