#pragma once
// Surface family constraints (YK14 §4.3): per cluster, the probabilities of being planar,
// spherical or cylindrical, and the family the cluster is converted to.
#include <vector>

#include "cohandle/model/surface.h"

namespace cohandle {

/// Per-surface shape scores from the PCA of its samples (λ1 >= λ2 >= λ3 the covariance
/// eigenvalues). `printed_planarity` selects YK14's C^p = 2(λ2 - λ3)/(λ1 + λ2 + λ3); otherwise
/// C^p = 1 - sqrt(λ3/λ2), which is ~1 for any flat patch however elongated. C^s = 3λ3/(λ1 + λ2 + λ3)
/// always. Fewer than 3 samples or no spread give 0 for both (a degenerate surface has no family).
struct FamilyScores {
  double planar = 0.0;     ///< C_i^p in [0, 1]
  double spherical = 0.0;  ///< C_i^s in [0, 1]
};

/// `samples` is #S x 3.
COHANDLE_EXPORT FamilyScores family_scores(const MatrixX3d& samples, bool printed_planarity);

/// True for the lateral surface of a cylinder primitive: primitive "cylinder" and name tag
/// "radial". Caps are flat and are left to the planarity score.
COHANDLE_EXPORT bool is_cylinder_radial(const Surface& surface);

struct ClusterFamily {
  SurfaceFamily family = SurfaceFamily::FreeForm;
  double p_plane = 0.0;     ///< mean C^p
  double p_sphere = 0.0;    ///< mean C^s
  double p_cylinder = 0.0;  ///< share of cylinder radial surfaces
};

/// The family of a cluster: the one with the highest probability above `threshold` (ties go to
/// cylinder, then plane, then sphere, the more specific evidence first), else FreeForm. An empty
/// cluster is FreeForm with zero probabilities.
COHANDLE_EXPORT ClusterFamily cluster_family(const std::vector<const Surface*>& surfaces, double threshold,
                                             bool printed_planarity);

}  // namespace cohandle
