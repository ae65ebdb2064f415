#include "tet_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <numeric>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <Eigen/Geometry>
#include <tetgen.h>

#include "cohandle/error.h"
#include "cohandle/geometry/check_closed_volume.h"
#include "cohandle/geometry/segment_pieces.h"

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

// A connected piece of a volume with at least this share of its area is meshed on its own; only
// pieces without area (which no closed volume has) join their nearest.
constexpr double kPieceAreaShare = 1e-9;

std::string number(double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", x);
  return buffer;
}

// TetGen's mesh of one closed, checked volume whose tetrahedra are at most `max_volume`.
TetMesh tetgen_volume(const Mesh& volume, double max_volume, const TetMeshOptions& options, const std::string& where) {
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


}  // namespace

TetMesh tetrahedralize_volume(const Mesh& volume, const TetMeshOptions& options, const std::string& where) {
  // TetGen is given only checked input: on its error path it may crash the process.
  const VolumeCheck check = check_closed_volume(volume);
  if (!check.ok) {
    throw InputError(where + ": the abstraction volume cannot be tetrahedralised: " + check.problem +
                     "; fix the abstraction (a closed, outward-oriented triangle volume is needed)");
  }
  if (!volume.V.allFinite()) throw InputError(where + ": the abstraction volume has non-finite vertices");
  // Every piece is meshed to the same tetrahedron size, a fraction of the whole volume.
  const double max_volume = options.max_tet_volume * std::abs(check.signed_volume);
  std::vector<int> all(static_cast<std::size_t>(volume.F.rows()));
  std::iota(all.begin(), all.end(), 0);
  const std::vector<std::vector<int>> pieces = segment_pieces(volume.V, volume.F, all, kPieceAreaShare);
  if (pieces.size() == 1) {
    if (self_intersects(volume)) {
      throw InputError(where + ": the abstraction volume intersects itself, which TetGen cannot mesh; fix the "
                       "abstraction or re-wrap the segment");
    }
    return tetgen_volume(volume, max_volume, options, where);
  }

  // Several closed pieces (a primitive per piece of the segment), which may overlap: each is
  // meshed on its own, and the meshes are put side by side. Rows [0, #volume.V) stay the volume's
  // vertices; each piece's Steiner points follow.
  TetMesh mesh;
  mesh.V = volume.V;
  mesh.boundary_faces.assign(static_cast<std::size_t>(volume.V.rows()), {});
  std::vector<Eigen::Vector4i> tets;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const std::string piece_where = where + ", piece " + std::to_string(k + 1) + " of " + std::to_string(pieces.size());
    // The piece as a volume of its own: its faces, its vertices renumbered in order of first use.
    std::vector<int> local_of(static_cast<std::size_t>(volume.V.rows()), -1), global_of;
    Mesh piece;
    piece.F.resize(static_cast<Eigen::Index>(pieces[k].size()), 3);
    for (std::size_t f = 0; f < pieces[k].size(); ++f) {
      for (int c = 0; c < 3; ++c) {
        const int v = volume.F(pieces[k][f], c);
        int& local = local_of[static_cast<std::size_t>(v)];
        if (local < 0) {
          local = static_cast<int>(global_of.size());
          global_of.push_back(v);
        }
        piece.F(static_cast<Eigen::Index>(f), c) = local;
      }
    }
    piece.V.resize(static_cast<Eigen::Index>(global_of.size()), 3);
    for (std::size_t v = 0; v < global_of.size(); ++v) piece.V.row(static_cast<Eigen::Index>(v)) = volume.V.row(global_of[v]);
    const VolumeCheck piece_check = check_closed_volume(piece);
    if (!piece_check.ok) {
      throw InputError(piece_where + ": the abstraction volume's piece cannot be tetrahedralised: " +
                       piece_check.problem + "; fix the abstraction (each piece must be a closed, outward-oriented "
                       "triangle volume)");
    }
    if (self_intersects(piece)) {
      throw InputError(piece_where + ": a piece of the abstraction volume intersects itself, which TetGen cannot "
                       "mesh; fix the abstraction or re-wrap the segment");
    }
    const TetMesh part = tetgen_volume(piece, max_volume, options, piece_where);
    // The piece's vertices: its input points keep their rows, its Steiner points are appended.
    const Eigen::Index base = mesh.V.rows();
    const Eigen::Index steiner = part.V.rows() - piece.V.rows();
    mesh.V.conservativeResize(base + steiner, Eigen::NoChange);
    mesh.boundary_faces.resize(static_cast<std::size_t>(base + steiner));
    const auto row_of = [&](int local) {
      return local < piece.V.rows() ? global_of[static_cast<std::size_t>(local)]
                                    : static_cast<int>(base + (local - piece.V.rows()));
    };
    for (Eigen::Index v = piece.V.rows(); v < part.V.rows(); ++v) mesh.V.row(row_of(static_cast<int>(v))) = part.V.row(v);
    for (Eigen::Index t = 0; t < part.T.rows(); ++t) {
      tets.emplace_back(row_of(part.T(t, 0)), row_of(part.T(t, 1)), row_of(part.T(t, 2)), row_of(part.T(t, 3)));
    }
    for (Eigen::Index v = 0; v < part.V.rows(); ++v) {
      std::vector<int>& faces = mesh.boundary_faces[static_cast<std::size_t>(row_of(static_cast<int>(v)))];
      for (int f : part.boundary_faces[static_cast<std::size_t>(v)]) faces.push_back(pieces[k][static_cast<std::size_t>(f)]);
      std::sort(faces.begin(), faces.end());
    }
    mesh.dropped_flat_tets += part.dropped_flat_tets;
  }
  mesh.T.resize(static_cast<Eigen::Index>(tets.size()), 4);
  for (std::size_t t = 0; t < tets.size(); ++t) mesh.T.row(static_cast<Eigen::Index>(t)) = tets[t].transpose();
  return mesh;
}

}  // namespace cohandle::fem
