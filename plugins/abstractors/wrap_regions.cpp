// wrap-regions: every segment abstracted by a closed envelope of its faces (CGAL 3D alpha
// wrapping, which accepts triangle soups, self-intersecting and non-manifold parts), split into
// planar, spherical, cylindrical and free-form regions; for segments that no single primitive
// fits (YK14 §4.1 "segment abstraction").
//
// Regions: CGAL's region growing on the wrap's faces finds planar regions (least-squares plane,
// distance and normal-angle thresholds). The faces of planar regions smaller than
// `min_region_size` and the faces no plane took form the curved part; each connected component
// of it that is large enough is classified by our own fits of a plane, a sphere and a cylinder
// to its samples (the family with the smallest RMS residual within `max_distance`, else
// free-form). What remains below `min_region_size` joins the neighbouring region it touches
// first in a breadth-first growth from the large regions.
//
// All CGAL code of the project that wrapping needs lives in this one translation unit: CGAL
// compiles slowly, and only this plugin links it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <iterator>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <stdexcept>
#include <string>
#include <vector>

#include <CGAL/AABB_face_graph_triangle_primitive.h>
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing.h>
#include <CGAL/Side_of_triangle_mesh.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing_on_polygon_mesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/alpha_wrap_3.h>
#include <Eigen/Eigenvalues>

#include "cohandle/core/format_number.h"
#include "cohandle/error.h"
#include "cohandle/geometry/check_closed_volume.h"
#include "cohandle/geometry/dominant_axis_tags.h"
#include "cohandle/geometry/face_set_moments.h"
#include "cohandle/geometry/pca.h"
#include "cohandle/geometry/sample_surface.h"
#include "cohandle/core/fnv1a.h"
#include "cohandle/plugin/manifest.h"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = Kernel::Point_3;
using WrapMesh = CGAL::Surface_mesh<Point3>;

struct WrapRegionsOptions {
  double alpha = 1.0 / 20.0;      ///< wrap alpha, fraction of the segment's bbox diagonal, [0.002, 0.5]
  double offset = 1.0 / 600.0;    ///< wrap offset, fraction of the diagonal, [1e-4, 0.1]
  double max_distance = 0.01;     ///< region growing and fit residual bound, fraction of the diagonal, [1e-4, 0.2]
  double max_angle_deg = 25.0;    ///< largest angle between a face and its plane, [1, 90]
  double min_region_size = 0.02;  ///< smallest region, share of the wrap's area, [0, 0.5]
  int samples = 2000;             ///< points sampled on each segment for the coverage, [100, 100000]
  double tolerance = 0.01;        ///< covered distance from the wrap, fraction of the diagonal, [0, 0.1]
  int surface_samples = 128;      ///< points sampled on each abstraction surface, [16, 4096]

  bool is_valid(std::string* why) const {
    auto fail = [why](const std::string& message) {
      if (why != nullptr) *why = message;
      return false;
    };
    if (!(alpha >= 0.002 && alpha <= 0.5)) return fail("alpha is " + cohandle::format_number(alpha) + ", must be in [0.002, 0.5]");
    if (!(offset >= 1e-4 && offset <= 0.1)) return fail("offset is " + cohandle::format_number(offset) + ", must be in [0.0001, 0.1]");
    if (!(max_distance >= 1e-4 && max_distance <= 0.2)) {
      return fail("max_distance is " + cohandle::format_number(max_distance) + ", must be in [0.0001, 0.2]");
    }
    if (!(max_angle_deg >= 1.0 && max_angle_deg <= 90.0)) {
      return fail("max_angle_deg is " + cohandle::format_number(max_angle_deg) + ", must be in [1, 90]");
    }
    if (!(min_region_size >= 0.0 && min_region_size <= 0.5)) {
      return fail("min_region_size is " + cohandle::format_number(min_region_size) + ", must be in [0, 0.5]");
    }
    if (samples < 100 || samples > 100000) return fail("samples is " + cohandle::format_number(samples) + ", must be in [100, 100000]");
    if (!(tolerance >= 0.0 && tolerance <= 0.1)) return fail("tolerance is " + cohandle::format_number(tolerance) + ", must be in [0, 0.1]");
    if (surface_samples < 16 || surface_samples > 4096) {
      return fail("surface_samples is " + cohandle::format_number(surface_samples) + ", must be in [16, 4096]");
    }
    return true;
  }
};

// The result of fitting one family to a region's samples.
struct FamilyFit {
  cohandle::SurfaceFamily family = cohandle::SurfaceFamily::FreeForm;
  std::vector<double> parameters;
  double residual = std::numeric_limits<double>::infinity();  ///< RMS distance of the samples
};

FamilyFit fit_plane(const cohandle::SurfaceSamples& s, const Eigen::Vector3d& mean_normal) {
  const cohandle::Pca spread = cohandle::pca(s.points);
  Eigen::Vector3d n = spread.axes.col(2);
  if (n.dot(mean_normal) < 0.0) n = -n;
  FamilyFit fit;
  fit.family = cohandle::SurfaceFamily::Plane;
  fit.parameters = {n.x(), n.y(), n.z(), n.dot(spread.mean)};
  fit.residual = std::sqrt(std::max(0.0, spread.sigma[2]));
  return fit;
}

// Algebraic least squares |p|² = 2 c·p + (r² - |c|²), then the RMS of | |p - c| - r |.
FamilyFit fit_sphere(const cohandle::SurfaceSamples& s) {
  const Eigen::Index n = s.points.rows();
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A.row(i) << 2.0 * s.points.row(i), 1.0;
    b[i] = s.points.row(i).squaredNorm();
  }
  const Eigen::Vector4d x = A.colPivHouseholderQr().solve(b);
  const Eigen::Vector3d c = x.head<3>();
  const double r2 = x[3] + c.squaredNorm();
  FamilyFit fit;
  if (!(r2 > 0.0) || !std::isfinite(r2)) return fit;
  const double r = std::sqrt(r2);
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double e = (s.points.row(i).transpose() - c).norm() - r;
    sum += e * e;
  }
  fit.family = cohandle::SurfaceFamily::Sphere;
  fit.parameters = {c.x(), c.y(), c.z(), r};
  fit.residual = std::sqrt(sum / static_cast<double>(n));
  return fit;
}

// The axis is the direction the normals are most perpendicular to (smallest eigenvector of
// Σ n nᵀ); the section is the algebraic least-squares circle of the points projected across it.
FamilyFit fit_cylinder(const cohandle::SurfaceSamples& s) {
  const Eigen::Index n = s.points.rows();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (Eigen::Index i = 0; i < n; ++i) scatter += s.normals.row(i).transpose() * s.normals.row(i);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  Eigen::Vector3d axis = eig.eigenvectors().col(0).normalized();
  // A canonical sign, so that equal inputs give equal parameters.
  Eigen::Index big = 0;
  axis.cwiseAbs().maxCoeff(&big);
  if (axis[big] < 0.0) axis = -axis;
  Eigen::Vector3d u = axis.unitOrthogonal();
  Eigen::Vector3d v = axis.cross(u);
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = s.points.row(i).transpose();
    const double pu = p.dot(u), pv = p.dot(v);
    A.row(i) << 2.0 * pu, 2.0 * pv, 1.0;
    b[i] = pu * pu + pv * pv;
  }
  const Eigen::Vector3d x = A.colPivHouseholderQr().solve(b);
  const double r2 = x[2] + x[0] * x[0] + x[1] * x[1];
  FamilyFit fit;
  if (!(r2 > 0.0) || !std::isfinite(r2)) return fit;
  const double r = std::sqrt(r2);
  double sum = 0.0, t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d p = s.points.row(i).transpose();
    const double e = std::hypot(p.dot(u) - x[0], p.dot(v) - x[1]) - r;
    sum += e * e;
    t_lo = std::min(t_lo, p.dot(axis));
    t_hi = std::max(t_hi, p.dot(axis));
  }
  const Eigen::Vector3d mid = x[0] * u + x[1] * v + 0.5 * (t_lo + t_hi) * axis;
  fit.family = cohandle::SurfaceFamily::Cylinder;
  fit.parameters = {mid.x(), mid.y(), mid.z(), axis.x(), axis.y(), axis.z(), r, t_hi - t_lo};
  fit.residual = std::sqrt(sum / static_cast<double>(n));
  return fit;
}

class WrapRegions : public cohandle::SegmentAbstractor {
 public:
  explicit WrapRegions(const nlohmann::json& params) {
    options_.alpha = params.value("alpha", options_.alpha);
    options_.offset = params.value("offset", options_.offset);
    options_.max_distance = params.value("max_distance", options_.max_distance);
    options_.max_angle_deg = params.value("max_angle_deg", options_.max_angle_deg);
    options_.min_region_size = params.value("min_region_size", options_.min_region_size);
    options_.samples = params.value("samples", options_.samples);
    options_.tolerance = params.value("tolerance", options_.tolerance);
    options_.surface_samples = params.value("surface_samples", options_.surface_samples);
    std::string why;
    if (!options_.is_valid(&why)) throw std::invalid_argument("wrap-regions: " + why);
  }

 private:
  cohandle::SegmentAbstraction abstract_segment(const cohandle::Shape& shape, int segment, const std::string& name,
                                                const std::vector<int>& faces,
                                                const cohandle::StageContext& context) const override {
    const cohandle::Mesh& mesh = shape.mesh;
    const std::string what = "shape '" + shape.id + "', segment '" + name + "'";
    // The segment as a soup with its own vertex numbering.
    std::map<int, std::size_t> vertex_of;
    std::vector<Point3> points;
    std::vector<std::array<std::size_t, 3>> triangles;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    for (int f : faces) {
      std::array<std::size_t, 3> t{};
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.F(f, k);
        auto [it, added] = vertex_of.emplace(v, points.size());
        if (added) points.emplace_back(mesh.V(v, 0), mesh.V(v, 1), mesh.V(v, 2));
        t[static_cast<std::size_t>(k)] = it->second;
        lo = lo.cwiseMin(mesh.V.row(v).transpose());
        hi = hi.cwiseMax(mesh.V.row(v).transpose());
      }
      triangles.push_back(t);
    }
    const double diagonal = (hi - lo).norm();
    const double area = cohandle::faces_area(mesh.V, mesh.F, faces);
    if (!(diagonal > 0.0) || !(area > 1e-12 * diagonal * diagonal)) {
      throw cohandle::InputError(what + " has no area (its " + std::to_string(faces.size()) +
                                     " faces are degenerate); remove those faces or give them the label of a "
                                     "neighbouring segment",
                                 {shape.source});
    }
    const std::uint64_t seed = cohandle::Fnv1a().add(context.seed).add(shape.id).add(static_cast<std::uint64_t>(segment)).value();

    WrapMesh wrap;
    CGAL::alpha_wrap_3(points, triangles, options_.alpha * diagonal, options_.offset * diagonal, wrap);
    cohandle::SegmentAbstraction result;
    result.segment = segment;
    result.volume = to_mesh(wrap);
    const cohandle::VolumeCheck check = cohandle::check_closed_volume(result.volume);
    if (!check.ok) {
      throw cohandle::InputError(what + ": the alpha wrap is not a valid closed volume (" + check.problem +
                                     "); try a larger alpha or offset for this stage",
                                 {shape.source});
    }
    const cohandle::Mesh& volume = result.volume;
    const std::size_t wrap_faces = static_cast<std::size_t>(volume.F.rows());

    std::vector<int> region = grow_regions(wrap, volume, diagonal);
    int region_count = 0;
    for (int r : region) region_count = std::max(region_count, r + 1);

    result.surfaces.resize(static_cast<std::size_t>(region_count));
    for (std::size_t f = 0; f < wrap_faces; ++f) {
      result.surfaces[static_cast<std::size_t>(region[f])].faces.push_back(static_cast<int>(f));
    }
    for (int r = 0; r < region_count; ++r) {
      cohandle::Surface& surface = result.surfaces[static_cast<std::size_t>(r)];
      surface.segment = segment;
      surface.primitive = "wrap";
      fill_geometry(volume, cohandle::Fnv1a().add(seed).add(static_cast<std::uint64_t>(r)).value(), diagonal, surface);
    }
    name_surfaces(name, result.surfaces);

    // Distances to the wrap: coverage and the original faces each surface accounts for.
    using Primitive = CGAL::AABB_face_graph_triangle_primitive<WrapMesh>;
    using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
    Tree tree(CGAL::faces(wrap).first, CGAL::faces(wrap).second, wrap);
    tree.accelerate_distance_queries();
    const cohandle::SurfaceSamples segment_samples =
        cohandle::sample_surface(mesh.V, mesh.F, faces, options_.samples, cohandle::Fnv1a().add(seed).add("coverage").value());
    // Covered as in primitive-fit: inside the volume, or outside by at most the tolerance.
    const double tolerance = options_.tolerance * diagonal;
    const CGAL::Side_of_triangle_mesh<WrapMesh, Kernel> side(wrap);
    int covered = 0;
    for (Eigen::Index i = 0; i < segment_samples.points.rows(); ++i) {
      const Point3 p(segment_samples.points(i, 0), segment_samples.points(i, 1), segment_samples.points(i, 2));
      if (side(p) != CGAL::ON_UNBOUNDED_SIDE || std::sqrt(tree.squared_distance(p)) <= tolerance) ++covered;
    }
    result.coverage = static_cast<double>(covered) / static_cast<double>(segment_samples.points.rows());
    for (int f : faces) {
      const Eigen::Vector3d c = (mesh.V.row(mesh.F(f, 0)) + mesh.V.row(mesh.F(f, 1)) + mesh.V.row(mesh.F(f, 2))).transpose() / 3.0;
      const auto hit = tree.closest_point_and_primitive(Point3(c.x(), c.y(), c.z()));
      const std::size_t wf = static_cast<std::size_t>(hit.second.idx());
      result.surfaces[static_cast<std::size_t>(region[wf])].support_faces.push_back(f);
    }
    return result;
  }

  static cohandle::Mesh to_mesh(const WrapMesh& wrap) {
    cohandle::Mesh out;
    out.V.resize(static_cast<Eigen::Index>(wrap.number_of_vertices()), 3);
    out.F.resize(static_cast<Eigen::Index>(wrap.number_of_faces()), 3);
    for (WrapMesh::Vertex_index v : wrap.vertices()) {
      const Point3& p = wrap.point(v);
      out.V.row(static_cast<Eigen::Index>(v.idx())) << p.x(), p.y(), p.z();
    }
    for (WrapMesh::Face_index f : wrap.faces()) {
      int k = 0;
      for (WrapMesh::Vertex_index v : CGAL::vertices_around_face(wrap.halfedge(f), wrap)) {
        if (k < 3) out.F(static_cast<Eigen::Index>(f.idx()), k) = static_cast<int>(v.idx());
        ++k;
      }
      if (k != 3) throw cohandle::NumericalError("alpha wrap produced a face with " + std::to_string(k) + " vertices");
    }
    return out;
  }

  // Region index per wrap face, regions numbered in order of their first face.
  std::vector<int> grow_regions(const WrapMesh& wrap, const cohandle::Mesh& volume, double diagonal) const {
    namespace PM = CGAL::Shape_detection::Polygon_mesh;
    using NeighborQuery = PM::One_ring_neighbor_query<WrapMesh>;
    using RegionType = PM::Least_squares_plane_fit_region<Kernel, WrapMesh>;
    using Sorting = PM::Least_squares_plane_fit_sorting<Kernel, WrapMesh, NeighborQuery>;
    using Growing = CGAL::Shape_detection::Region_growing<WrapMesh::Face_range, NeighborQuery, RegionType,
                                                          Sorting::Seed_map>;
    const std::size_t n = static_cast<std::size_t>(volume.F.rows());
    NeighborQuery neighbors(wrap);
    // The point maps must be given: a default-constructed Surface_mesh property map is null.
    RegionType plane_region(wrap, options_.max_distance * diagonal, options_.max_angle_deg, 1, wrap.points());
    Sorting sorting(wrap, neighbors, wrap.points());
    sorting.sort();
    // Region_growing keeps a reference to the range: it must outlive `growing`.
    const WrapMesh::Face_range face_range = CGAL::faces(wrap);
    Growing growing(face_range, neighbors, plane_region, sorting.seed_map());
    std::vector<std::vector<std::size_t>> planes;
    growing.detect(std::back_inserter(planes));

    std::vector<double> face_area(n);
    double total = 0.0;
    for (std::size_t f = 0; f < n; ++f) {
      face_area[f] = cohandle::faces_area(volume.V, volume.F, {static_cast<int>(f)});
      total += face_area[f];
    }
    const double min_area = options_.min_region_size * total;
    auto region_area = [&](const std::vector<std::size_t>& r) {
      double a = 0.0;
      for (std::size_t f : r) a += face_area[f];
      return a;
    };
    std::vector<std::vector<std::size_t>> face_neighbors(n);
    for (std::size_t f = 0; f < n; ++f) {
      for (WrapMesh::Face_index g : CGAL::faces_around_face(wrap.halfedge(WrapMesh::Face_index(static_cast<WrapMesh::size_type>(f))), wrap)) {
        if (g != WrapMesh::null_face()) face_neighbors[f].push_back(static_cast<std::size_t>(g.idx()));
      }
    }

    // Large planes keep their label; everything else is curved for now.
    constexpr int kUnset = -1;
    std::vector<int> label(n, kUnset);
    int next = 0;
    for (const std::vector<std::size_t>& r : planes) {
      if (region_area(r) < min_area || r.empty()) continue;
      for (std::size_t f : r) label[f] = next;
      ++next;
    }
    // Connected components of the curved faces; the large ones become regions of their own.
    std::vector<int> component(n, kUnset);
    for (std::size_t seed_face = 0; seed_face < n; ++seed_face) {
      if (label[seed_face] != kUnset || component[seed_face] != kUnset) continue;
      std::vector<std::size_t> members{seed_face};
      component[seed_face] = 0;
      for (std::size_t i = 0; i < members.size(); ++i) {
        for (std::size_t g : face_neighbors[members[i]]) {
          if (label[g] == kUnset && component[g] == kUnset) {
            component[g] = 0;
            members.push_back(g);
          }
        }
      }
      if (region_area(members) >= min_area || next == 0) {
        for (std::size_t f : members) label[f] = next;
        ++next;
      }
    }
    // What is left joins the region its breadth-first growth reaches first.
    std::deque<std::size_t> queue;
    for (std::size_t f = 0; f < n; ++f) {
      if (label[f] != kUnset) queue.push_back(f);
    }
    while (!queue.empty()) {
      const std::size_t f = queue.front();
      queue.pop_front();
      for (std::size_t g : face_neighbors[f]) {
        if (label[g] == kUnset) {
          label[g] = label[f];
          queue.push_back(g);
        }
      }
    }
    merge_curved(volume, face_neighbors, diagonal, label, next);
    // Renumber by first face, so that the numbering depends on the wrap only.
    std::vector<int> renumber(static_cast<std::size_t>(next), kUnset);
    int count = 0;
    for (std::size_t f = 0; f < n; ++f) {
      int& r = renumber[static_cast<std::size_t>(label[f])];
      if (r == kUnset) r = count++;
      label[f] = r;
    }
    return label;
  }

  // Region growing cuts a curved surface into planar facets (a wheel's tread into strips of
  // max_angle_deg). Adjacent regions whose union is no plane but a sphere or cylinder within
  // max_distance are merged, pair by pair in a fixed order, until no pair qualifies.
  void merge_curved(const cohandle::Mesh& volume, const std::vector<std::vector<std::size_t>>& face_neighbors,
                    double diagonal, std::vector<int>& label, int regions) const {
    const std::size_t n = label.size();
    // The fits on the wrap's vertices and face centroids, with the normals of their faces.
    cohandle::MatrixX3d corner(4 * n, 3), normal(4 * n, 3);
    for (std::size_t f = 0; f < n; ++f) {
      const Eigen::Vector3d a = volume.V.row(volume.F(static_cast<Eigen::Index>(f), 0)).transpose();
      const Eigen::Vector3d b = volume.V.row(volume.F(static_cast<Eigen::Index>(f), 1)).transpose();
      const Eigen::Vector3d c = volume.V.row(volume.F(static_cast<Eigen::Index>(f), 2)).transpose();
      const Eigen::Vector3d nf = (b - a).cross(c - a).normalized();
      const Eigen::Index r = static_cast<Eigen::Index>(4 * f);
      corner.row(r) = a.transpose();
      corner.row(r + 1) = b.transpose();
      corner.row(r + 2) = c.transpose();
      corner.row(r + 3) = ((a + b + c) / 3.0).transpose();
      for (int k = 0; k < 4; ++k) normal.row(r + k) = nf.transpose();
    }
    const double bound = options_.max_distance * diagonal;
    auto curved_union = [&](int r, int s) {
      std::vector<std::size_t> members;
      for (std::size_t f = 0; f < n; ++f) {
        if (label[f] == r || label[f] == s) members.push_back(f);
      }
      cohandle::SurfaceSamples samples;
      samples.points.resize(static_cast<Eigen::Index>(4 * members.size()), 3);
      samples.normals.resize(static_cast<Eigen::Index>(4 * members.size()), 3);
      Eigen::Vector3d mean_normal = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < members.size(); ++i) {
        for (int k = 0; k < 4; ++k) {
          const Eigen::Index from = static_cast<Eigen::Index>(4 * members[i]) + k;
          const Eigen::Index to = static_cast<Eigen::Index>(4 * i) + k;
          samples.points.row(to) = corner.row(from);
          samples.normals.row(to) = normal.row(from);
        }
        mean_normal += normal.row(static_cast<Eigen::Index>(4 * members[i])).transpose();
      }
      if (fit_plane(samples, mean_normal).residual <= bound) return false;
      for (const FamilyFit& fit : {fit_sphere(samples), fit_cylinder(samples)}) {
        const bool plausible =
            !fit.parameters.empty() && fit.parameters[fit.family == cohandle::SurfaceFamily::Sphere ? 3 : 6] <= diagonal;
        if (plausible && fit.residual <= bound) return true;
      }
      return false;
    };
    std::set<std::pair<int, int>> rejected;
    for (bool changed = true; changed && regions > 1;) {
      changed = false;
      std::set<std::pair<int, int>> pairs;
      for (std::size_t f = 0; f < n; ++f) {
        for (std::size_t g : face_neighbors[f]) {
          if (label[f] < label[g]) pairs.emplace(label[f], label[g]);
        }
      }
      for (const std::pair<int, int>& p : pairs) {
        if (rejected.count(p) != 0) continue;
        if (curved_union(p.first, p.second)) {
          for (int& l : label) {
            if (l == p.second) l = p.first;
          }
          // Pairs with the grown region must be tested again.
          for (auto it = rejected.begin(); it != rejected.end();) {
            it = (it->first == p.first || it->second == p.first) ? rejected.erase(it) : std::next(it);
          }
          changed = true;
          break;
        }
        rejected.insert(p);
      }
    }
  }

  void fill_geometry(const cohandle::Mesh& volume, std::uint64_t seed, double diagonal,
                     cohandle::Surface& surface) const {
    const cohandle::FaceSetMoments m = cohandle::face_set_moments(volume.V, volume.F, surface.faces);
    surface.area = m.area;
    surface.normal = m.area_normal / m.area;
    surface.centroid = m.area_centroid / m.area;
    const cohandle::SurfaceSamples samples =
        cohandle::sample_surface(volume.V, volume.F, surface.faces, options_.surface_samples, seed);
    surface.samples = samples.points;
    surface.pca_frame = cohandle::pca(surface.samples).axes;

    // A plane whenever one fits within max_distance: a nearly flat patch also fits a huge
    // sphere or cylinder, often with a smaller residual. Otherwise the sphere or cylinder of
    // smaller residual within the bound whose radius stays below the segment's diagonal.
    const double bound = options_.max_distance * diagonal;
    FamilyFit best = fit_plane(samples, surface.normal);
    if (!(best.residual <= bound)) {
      best = FamilyFit();
      for (const FamilyFit& fit : {fit_sphere(samples), fit_cylinder(samples)}) {
        const bool plausible = !fit.parameters.empty() && fit.parameters[fit.family == cohandle::SurfaceFamily::Sphere ? 3 : 6] <= diagonal;
        if (plausible && fit.residual <= bound && fit.residual < best.residual) best = fit;
      }
    }
    surface.family = best.family;
    surface.parameters = best.parameters;  // empty for free-form
  }

  // "<segment>:<tag>": planes and free-form regions by the dominant axis of their normal (unique
  // among the six largest; further ones get ".2", ".3", ...), spheres and cylinders "radial".
  static void name_surfaces(const std::string& segment, std::vector<cohandle::Surface>& surfaces) {
    std::vector<std::size_t> order(surfaces.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return surfaces[a].area > surfaces[b].area; });
    std::vector<std::size_t> axial;
    std::vector<Eigen::Vector3d> normals;
    for (std::size_t i : order) {
      const cohandle::Surface& s = surfaces[i];
      const bool radial = s.family == cohandle::SurfaceFamily::Sphere || s.family == cohandle::SurfaceFamily::Cylinder;
      if (!radial && s.normal.norm() > 1e-9 && axial.size() < 6) {
        axial.push_back(i);
        normals.push_back(s.normal.normalized());
      }
    }
    std::vector<std::string> tags(surfaces.size());
    const std::vector<std::string> axis_tags = cohandle::dominant_axis_tags(normals);
    for (std::size_t k = 0; k < axial.size(); ++k) tags[axial[k]] = axis_tags[k];
    std::map<std::string, int> used;
    for (const std::string& t : axis_tags) used[t] = 1;
    for (std::size_t i : order) {
      if (!tags[i].empty()) continue;
      const cohandle::Surface& s = surfaces[i];
      std::string base = "radial";
      if (s.family != cohandle::SurfaceFamily::Sphere && s.family != cohandle::SurfaceFamily::Cylinder) {
        base = "free";
        if (s.normal.norm() > 1e-9) {
          Eigen::Index axis = 0;
          s.normal.cwiseAbs().maxCoeff(&axis);
          base = std::string(s.normal[axis] >= 0.0 ? "+" : "-") + "xyz"[axis];
        }
      }
      const int n = ++used[base];
      tags[i] = n == 1 ? base : base + "." + std::to_string(n);
    }
    for (std::size_t i = 0; i < surfaces.size(); ++i) surfaces[i].name = segment + ":" + tags[i];
  }

  WrapRegionsOptions options_;
};

}  // namespace

COHANDLE_PLUGIN("wrap-regions", "1.0.0", "Segment abstraction by alpha wrapping and region growing") {
  WrapRegionsOptions defaults;
  cohandle::ParamSchema schema;
  schema.add_double("alpha", defaults.alpha,
                    "alpha of the wrap: the size of the smallest cavity or gap the envelope does not enter", 0.002,
                    0.5, "fraction of the segment's bbox diagonal");
  schema.add_double("offset", defaults.offset, "distance of the envelope from the segment's faces", 1e-4, 0.1,
                    "fraction of the segment's bbox diagonal");
  schema.add_double("max_distance", defaults.max_distance,
                    "largest distance of a face from its region's plane, and largest RMS residual of a region's "
                    "plane, sphere or cylinder fit",
                    1e-4, 0.2, "fraction of the segment's bbox diagonal");
  schema.add_double("max_angle_deg", defaults.max_angle_deg,
                    "largest angle between a face's normal and its region's plane normal", 1.0, 90.0, "degrees");
  schema.add_double("min_region_size", defaults.min_region_size,
                    "regions smaller than this join a neighbouring region", 0.0, 0.5, "share of the wrap's area");
  schema.add_int("samples", defaults.samples, "points sampled on each segment to measure its coverage", 100, 100000);
  schema.add_double("tolerance", defaults.tolerance,
                    "how far beyond the offset a segment sample may lie from the wrap and still count as covered",
                    0.0, 0.1, "fraction of the segment's bbox diagonal");
  schema.add_int("surface_samples", defaults.surface_samples, "points sampled on each abstraction surface", 16,
                 4096);
  registrar.add<WrapRegions>("wrap-regions",
                             "each segment becomes its alpha wrap (closed, 2-manifold, also for soups), split by "
                             "region growing into planar, spherical, cylindrical and free-form surfaces",
                             schema);
}
