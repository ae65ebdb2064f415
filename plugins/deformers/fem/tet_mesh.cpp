#include "tet_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <Eigen/Geometry>
#include <tetgen.h>

#include "cohandle/error.h"
#include "cohandle/geometry/check_closed_volume.h"

namespace cohandle::fem {

double signed_tet_volume(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                         const Eigen::Vector3d& d) {
  return (b - a).dot((c - a).cross(d - a)) / 6.0;
}

double shape_quality(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                     const Eigen::Vector3d& d) {
  const double longest = std::max({(a - b).norm(), (a - c).norm(), (a - d).norm(), (b - c).norm(), (b - d).norm(),
                                   (c - d).norm()});
  if (!(longest > 0.0)) return 0.0;
  return 6.0 * std::sqrt(2.0) * std::abs(signed_tet_volume(a, b, c, d)) / (longest * longest * longest);
}

Eigen::Vector3d triangle_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                     const Eigen::Vector3d& c) {
  const Eigen::Vector3d e0 = b - a;
  const Eigen::Vector3d e1 = c - a;
  const Eigen::Vector3d r = p - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1);
  const double d20 = r.dot(e0), d21 = r.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  if (!(den > 0.0)) return Eigen::Vector3d(1.0, 0.0, 0.0);
  const double v = (d11 * d20 - d01 * d21) / den;
  const double w = (d00 * d21 - d01 * d20) / den;
  return Eigen::Vector3d(1.0 - v - w, v, w);
}

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d l = triangle_barycentric(p, a, b, c);
  if (l.minCoeff() >= 0.0) return (p - (l(0) * a + l(1) * b + l(2) * c)).norm();
  // Outside the triangle in its plane: the nearest point is on an edge.
  const auto segment = [&](const Eigen::Vector3d& s, const Eigen::Vector3d& t) {
    const Eigen::Vector3d e = t - s;
    const double len2 = e.squaredNorm();
    const double u = len2 > 0.0 ? std::clamp((p - s).dot(e) / len2, 0.0, 1.0) : 0.0;
    return (p - (s + u * e)).norm();
  };
  return std::min({segment(a, b), segment(b, c), segment(c, a)});
}

namespace {

// Whether two triangles of the closed volume intersect other than along shared edges and
// vertices (CGAL's exact predicates). TetGen crashes on such input instead of reporting it.
bool self_intersects(const Mesh& volume) {
  using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
  std::vector<Kernel::Point_3> points;
  points.reserve(static_cast<std::size_t>(volume.V.rows()));
  for (Eigen::Index v = 0; v < volume.V.rows(); ++v) points.emplace_back(volume.V(v, 0), volume.V(v, 1), volume.V(v, 2));
  std::vector<std::array<std::size_t, 3>> triangles;
  for (Eigen::Index f = 0; f < volume.F.rows(); ++f) {
    triangles.push_back({static_cast<std::size_t>(volume.F(f, 0)), static_cast<std::size_t>(volume.F(f, 1)),
                         static_cast<std::size_t>(volume.F(f, 2))});
  }
  CGAL::Surface_mesh<Kernel::Point_3> mesh;
  CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, triangles, mesh);
  return CGAL::Polygon_mesh_processing::does_self_intersect(mesh);
}

std::string number(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", x);
  return buffer;
}

}  // namespace

TetMesh tetrahedralize_volume(const Mesh& volume, const TetMeshOptions& options, const std::string& where) {
  // TetGen is given only checked input: on its error path it may crash the process.
  const VolumeCheck check = check_closed_volume(volume);
  if (!check.ok) {
    throw InputError(where + ": the abstraction volume cannot be tetrahedralised: " + check.problem +
                     "; fix the abstraction (a closed, outward-oriented triangle volume is needed)");
  }
  if (!volume.V.allFinite()) throw InputError(where + ": the abstraction volume has non-finite vertices");
  if (self_intersects(volume)) {
    throw InputError(where + ": the abstraction volume intersects itself, which TetGen cannot mesh; fix the "
                     "abstraction or re-wrap the segment");
  }

  // Heap objects: leaked if TetGen throws (see the header).
  auto* in = new tetgenio;
  auto* out = new tetgenio;
  in->firstnumber = 0;
  in->numberofpoints = static_cast<int>(volume.V.rows());
  in->pointlist = new REAL[static_cast<std::size_t>(3 * volume.V.rows())];
  for (Eigen::Index v = 0; v < volume.V.rows(); ++v) {
    for (int k = 0; k < 3; ++k) in->pointlist[3 * v + k] = volume.V(v, k);
  }
  in->numberoffacets = static_cast<int>(volume.F.rows());
  in->facetlist = new tetgenio::facet[static_cast<std::size_t>(volume.F.rows())];
  in->facetmarkerlist = new int[static_cast<std::size_t>(volume.F.rows())];
  for (Eigen::Index f = 0; f < volume.F.rows(); ++f) {
    tetgenio::facet& facet = in->facetlist[f];
    tetgenio::init(&facet);
    facet.numberofpolygons = 1;
    facet.polygonlist = new tetgenio::polygon[1];
    tetgenio::init(&facet.polygonlist[0]);
    facet.polygonlist[0].numberofvertices = 3;
    facet.polygonlist[0].vertexlist = new int[3];
    for (int k = 0; k < 3; ++k) facet.polygonlist[0].vertexlist[k] = volume.F(f, k);
    // Marker f + 1 (0 means "no facet" to TetGen): the output boundary faces name their facet.
    in->facetmarkerlist[f] = static_cast<int>(f) + 1;
  }
  const double max_volume = options.max_tet_volume * std::abs(check.signed_volume);
  // p: piecewise linear complex; z: zero-based; Q: quiet; M: keep coplanar facets apart, so that
  // every output boundary face names one input triangle.
  std::string switches = "pzQMq" + number(options.quality_ratio) + "a" + number(max_volume);
  if (options.keep_boundary) switches += "Y";
  std::vector<char> switch_buffer(switches.begin(), switches.end());
  switch_buffer.push_back('\0');
  try {
    // TetGen is not safe to call from two threads at once (its exact predicates keep their
    // error bounds in globals that each call sets up again): with segments prepared in
    // parallel it sometimes failed an assertion (interiorangle: lenlen != 0) and aborted the
    // process at --threads 2. One call at a time; the rest of the preparation stays parallel.
    static std::mutex tetgen_mutex;
    std::lock_guard<std::mutex> lock(tetgen_mutex);
    tetrahedralize(switch_buffer.data(), in, out);
  } catch (int code) {
    throw InputError(where + ": TetGen refused the abstraction volume (error " + std::to_string(code) +
                     ", e.g. self-intersecting or nearly coincident triangles); fix the abstraction or "
                     "re-wrap the segment");
  }
  if (out->numberoftetrahedra <= 0 || out->numberofpoints < in->numberofpoints) {
    delete in;
    delete out;
    throw InputError(where + ": TetGen produced no tetrahedra for the abstraction volume");
  }

  TetMesh mesh;
  const int n = out->numberofpoints;
  mesh.V.resize(n, 3);
  for (int v = 0; v < n; ++v) {
    for (int k = 0; k < 3; ++k) mesh.V(v, k) = out->pointlist[3 * v + k];
  }
  // The tetrahedra, positively oriented, without the flat ones (see the header).
  mesh.T.resize(out->numberoftetrahedra, 4);
  int kept = 0;
  for (int t = 0; t < out->numberoftetrahedra; ++t) {
    Eigen::Vector4i tet;
    for (int k = 0; k < 4; ++k) tet(k) = out->tetrahedronlist[t * out->numberofcorners + k];
    const Eigen::Vector3d a = mesh.V.row(tet(0)).transpose(), b = mesh.V.row(tet(1)).transpose(),
                          c = mesh.V.row(tet(2)).transpose(), d = mesh.V.row(tet(3)).transpose();
    if (!(shape_quality(a, b, c, d) >= kFlatTetQuality)) {
      ++mesh.dropped_flat_tets;
      continue;
    }
    if (signed_tet_volume(a, b, c, d) < 0.0) std::swap(tet(2), tet(3));
    mesh.T.row(kept++) = tet.transpose();
  }
  mesh.T.conservativeResize(kept, 4);
  if (kept == 0) {
    delete in;
    delete out;
    throw InputError(where + ": TetGen's " + std::to_string(mesh.dropped_flat_tets) +
                     " tetrahedra of the abstraction volume are all flat (no volume); fix the abstraction");
  }

  // Boundary vertices and the input triangles they lie on, from the output boundary faces.
  mesh.boundary_faces.assign(static_cast<std::size_t>(n), {});
  const bool have_markers = out->trifacelist != nullptr && out->trifacemarkerlist != nullptr;
  for (int f = 0; have_markers && f < out->numberoftrifaces; ++f) {
    const int marker = out->trifacemarkerlist[f];
    if (marker <= 0 || marker > volume.F.rows()) continue;
    for (int k = 0; k < 3; ++k) {
      std::vector<int>& faces = mesh.boundary_faces[static_cast<std::size_t>(out->trifacelist[3 * f + k])];
      if (std::find(faces.begin(), faces.end(), marker - 1) == faces.end()) faces.push_back(marker - 1);
    }
  }
  delete in;
  delete out;
  if (!have_markers) {
    throw InputError(where + ": TetGen returned no boundary faces for the abstraction volume");
  }
  for (std::vector<int>& faces : mesh.boundary_faces) std::sort(faces.begin(), faces.end());
  return mesh;
}

}  // namespace cohandle::fem
