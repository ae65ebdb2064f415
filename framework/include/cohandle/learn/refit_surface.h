#pragma once
// Refitting a surface to its cluster's family on the original model points (YK14 §4.3).
//
// Parameter layouts (Surface::parameters):
//   plane     n (3, outward unit normal), d            with n·x = d
//   sphere    c (3), r
//   cylinder  p (3, axis midpoint), a (3, unit axis), r, l (axis extent of the points)
//   free-form o (3), u (3), v (3), w (3), degree (2 or 3), then the height-field coefficients
//             of h(x, y) = Σ c_ij x^i y^j, i + j <= degree, ordered by total degree then by
//             decreasing power of x (1, x, y, x², xy, y², x³, ...); a point is o + x u + y v + h w.
#include <vector>

#include "cohandle/model/surface.h"

namespace cohandle {

struct SurfaceFit {
  SurfaceFamily family = SurfaceFamily::FreeForm;
  std::vector<double> parameters;  ///< in the layout above
  double rms = 0.0;                ///< root-mean-square distance of the points to the fit
  bool ok = false;                 ///< false: too few points or a degenerate configuration
};

/// Points of the original mesh accounted for by `faces`: their distinct vertices and the face
/// centroids (so large triangles still weigh in). Faces out of range throw InputError.
COHANDLE_EXPORT MatrixX3d support_points(const Mesh& mesh, const std::vector<int>& faces);

/// PCA plane of `points` (>= 3, not collinear), normal oriented along `outward`.
COHANDLE_EXPORT SurfaceFit fit_plane(const MatrixX3d& points, const Eigen::Vector3d& outward);
/// Algebraic least-squares sphere |x|² = 2 c·x + (r² - |c|²) (>= 4 points, not coplanar).
COHANDLE_EXPORT SurfaceFit fit_sphere(const MatrixX3d& points);
/// Least squares on the distance to an axis, by damped Gauss-Newton from `initial` (a cylinder
/// parameter vector; when it has fewer than 8 entries the start is the PCA axis with the
/// smallest spread around it). Needs >= 6 points.
COHANDLE_EXPORT SurfaceFit fit_cylinder(const MatrixX3d& points, const std::vector<double>& initial);
/// Quadratic height field over the PCA plane of `points` (w along `outward`); cubic when that
/// multiplies the rms by at most `cubic_gain`, there are at least 20 points and the quadratic's
/// rms exceeds 1e-4 of the points' largest standard deviation. Needs >= 6 points.
COHANDLE_EXPORT SurfaceFit fit_free_form(const MatrixX3d& points, const Eigen::Vector3d& outward,
                                         double cubic_gain);

/// Projects `points` (#P x 3) onto a fit (the closest point for plane, sphere and cylinder; the
/// height-field point above the same (x, y) for free-form). Returns the points unchanged when
/// `fit.ok` is false.
COHANDLE_EXPORT MatrixX3d project_onto(const SurfaceFit& fit, const MatrixX3d& points);

/// The surface refit to `family` on the points of `original` named by its support faces (its own
/// samples when it has too few of those). On success family and parameters are replaced, the
/// samples re-projected and centroid/pca_frame recomputed from them; faces, area and normal are
/// kept. When the fit fails the surface is returned unchanged and *ok (if given) is false.
COHANDLE_EXPORT Surface refit_surface(const Surface& surface, const Mesh& original, SurfaceFamily family,
                                      double cubic_gain, bool* ok = nullptr);

}  // namespace cohandle
