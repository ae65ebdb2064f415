#include "common/handle_vertices.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/Geometry>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/geometry/triangle_distance.h"

namespace cohandle::deform {

namespace {

double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

double distance_to_faces(const Mesh& volume, const std::vector<int>& faces, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int f : faces) {
    best = std::min(best, point_triangle_distance(p, volume.V.row(volume.F(f, 0)).transpose(),
                                                  volume.V.row(volume.F(f, 1)).transpose(),
                                                  volume.V.row(volume.F(f, 2)).transpose()));
  }
  return best;
}

namespace {

std::string where(const HandleIndex& index, std::size_t segment) {
  return "shape '" + index.shape_id + "', abstraction segment " + std::to_string(segment);
}

}  // namespace

double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                               const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  const double edges = std::min({point_segment_distance(p, a, b), point_segment_distance(p, b, c),
                                 point_segment_distance(p, c, a)});
  if (!(n2 > 1e-30 * std::max((b - a).squaredNorm(), (c - a).squaredNorm()))) return edges;
  // Barycentric coordinates of p's projection; inside the triangle the plane distance is the
  // answer, outside the nearest point is on an edge.
  const Eigen::Vector3d q = p - (p - a).dot(n) / n2 * n;
  const double u = (b - q).cross(c - q).dot(n) / n2;
  const double v = (c - q).cross(a - q).dot(n) / n2;
  const double w = 1.0 - u - v;
  if (u >= 0.0 && v >= 0.0 && w >= 0.0) return std::abs((p - a).dot(n)) / std::sqrt(n2);
  return edges;
}

HandleIndex index_handles(const Shape& shape, const ShapeSegmentation& segmentation,
                          const std::vector<std::string>& segment_names, const Abstraction& abstraction,
                          double match_distance, int threads) {
  HandleIndex index;
  index.shape_id = shape.id;
  index.mesh = shape.mesh;
  index.abstraction = abstraction;
  index.match_distance = match_distance;
  const Mesh& mesh = index.mesh;
  const Eigen::Index nv = mesh.V.rows(), nf = mesh.F.rows();
  if (nv == 0 || nf == 0) throw InputError("shape '" + shape.id + "' has an empty mesh; there is nothing to deform");
  if (static_cast<Eigen::Index>(segmentation.face_segment.size()) != nf) {
    throw InputError("shape '" + shape.id + "': the segmentation has " + std::to_string(segmentation.face_segment.size()) +
                     " face labels for " + std::to_string(nf) + " faces (segment the shape's current mesh)");
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int c = 0; c < 3; ++c) {
      if (mesh.F(f, c) < 0 || mesh.F(f, c) >= nv) {
        throw InputError("shape '" + shape.id + "': face " + std::to_string(f) + " names a missing vertex");
      }
    }
  }
  const std::size_t ns = abstraction.segments.size();
  index.segment_vertices.resize(ns);
  index.surface_vertices.resize(ns);
  for (std::size_t s = 0; s < ns; ++s) {
    const SegmentAbstraction& seg = abstraction.segments[s];
    if (seg.segment < 0 || seg.segment >= static_cast<int>(segment_names.size())) {
      throw InputError(where(index, s) + " names segment " + std::to_string(seg.segment) + " but there are " +
                       std::to_string(segment_names.size()) + " segment names");
    }
    const std::string label = where(index, s) + " ('" + segment_names[static_cast<std::size_t>(seg.segment)] + "')";
    const Eigen::Index vv = seg.volume.V.rows();
    for (Eigen::Index f = 0; f < seg.volume.F.rows(); ++f) {
      for (int c = 0; c < 3; ++c) {
        if (seg.volume.F(f, c) < 0 || seg.volume.F(f, c) >= vv) {
          throw InputError(label + ": volume face " + std::to_string(f) + " names a missing volume vertex");
        }
      }
    }
    std::vector<char> in_segment(static_cast<std::size_t>(nv), 0);
    for (Eigen::Index f = 0; f < nf; ++f) {
      if (segmentation.face_segment[static_cast<std::size_t>(f)] != seg.segment) continue;
      for (int c = 0; c < 3; ++c) in_segment[static_cast<std::size_t>(mesh.F(f, c))] = 1;
    }
    for (Eigen::Index v = 0; v < nv; ++v) {
      if (in_segment[static_cast<std::size_t>(v)]) index.segment_vertices[s].push_back(static_cast<int>(v));
    }
    const std::size_t nsurf = seg.surfaces.size();
    for (std::size_t j = 0; j < nsurf; ++j) {
      for (int f : seg.surfaces[j].faces) {
        if (f < 0 || f >= seg.volume.F.rows()) {
          throw InputError(label + ": surface '" + seg.surfaces[j].name + "' lists volume face " + std::to_string(f) +
                           " of " + std::to_string(seg.volume.F.rows()));
        }
      }
      for (int f : seg.surfaces[j].support_faces) {
        if (f < 0 || f >= nf) {
          throw InputError(label + ": surface '" + seg.surfaces[j].name + "' lists support face " + std::to_string(f) +
                           " but the shape has " + std::to_string(nf) + " faces");
        }
      }
    }
    // Per segment vertex: its distance to each surface (the candidates' filter and, for surfaces
    // without support faces, the nearest-surface rule).
    const std::vector<int>& verts = index.segment_vertices[s];
    std::vector<double> distance(verts.size() * nsurf, 0.0);
    parallel_for(verts.size(), threads, [&](std::size_t k) {
      const Eigen::Vector3d p = mesh.V.row(verts[k]).transpose();
      for (std::size_t j = 0; j < nsurf; ++j) distance[k * nsurf + j] = distance_to_faces(seg.volume, seg.surfaces[j].faces, p);
    });
    index.surface_vertices[s].resize(nsurf);
    for (std::size_t j = 0; j < nsurf; ++j) {
      const Surface& surface = seg.surfaces[j];
      std::vector<char> candidate(static_cast<std::size_t>(nv), 0);
      if (!surface.support_faces.empty()) {
        for (int f : surface.support_faces) {
          for (int c = 0; c < 3; ++c) candidate[static_cast<std::size_t>(mesh.F(f, c))] = 1;
        }
      }
      for (std::size_t k = 0; k < verts.size(); ++k) {
        const double d = distance[k * nsurf + j];
        if (!(d <= match_distance)) continue;
        bool take = false;
        if (!surface.support_faces.empty()) {
          take = candidate[static_cast<std::size_t>(verts[k])] != 0;
        } else {
          take = true;
          for (std::size_t o = 0; o < nsurf && take; ++o) {
            if (o != j && distance[k * nsurf + o] < d) take = false;
          }
        }
        if (take) index.surface_vertices[s][j].push_back(verts[k]);
      }
    }
  }
  return index;
}

void check_request(const HandleIndex& index, const DeformRequest& request) {
  const std::size_t ns = index.abstraction.segments.size();
  for (std::size_t t = 0; t < request.targets.size(); ++t) {
    const SurfaceTarget& target = request.targets[t];
    const std::string name = "deform request of shape '" + index.shape_id + "', target " + std::to_string(t);
    if (target.segment_index < 0 || target.segment_index >= static_cast<int>(ns)) {
      throw InputError(name + " names abstraction segment " + std::to_string(target.segment_index) +
                       " but the abstraction has " + std::to_string(ns) + " segments");
    }
    const SegmentAbstraction& seg = index.abstraction.segments[static_cast<std::size_t>(target.segment_index)];
    if (target.surface < 0 || target.surface >= static_cast<int>(seg.surfaces.size())) {
      throw InputError(name + " names surface " + std::to_string(target.surface) + " but segment " +
                       std::to_string(target.segment_index) + " has " + std::to_string(seg.surfaces.size()) +
                       " surfaces");
    }
    if (!target.transform.matrix().allFinite()) throw InputError(name + " has a non-finite transform");
    for (const auto& [vertex, position] : target.vertex_targets) {
      if (vertex < 0 || vertex >= seg.volume.V.rows()) {
        throw InputError(name + " targets volume vertex " + std::to_string(vertex) + " but the volume has " +
                         std::to_string(seg.volume.V.rows()) + " vertices");
      }
      if (!position.allFinite()) {
        throw InputError(name + ": the target of volume vertex " + std::to_string(vertex) + " is not finite");
      }
    }
  }
}

Eigen::Vector3d target_position(const HandleIndex& index, const SurfaceTarget& target, const Eigen::Vector3d& p) {
  if (!moves(target)) return p;
  if (target.vertex_targets.empty()) return target.transform * p;
  const SegmentAbstraction& seg = index.abstraction.segments[static_cast<std::size_t>(target.segment_index)];
  const Surface& surface = seg.surfaces[static_cast<std::size_t>(target.surface)];
  // The later of two targets for one volume vertex wins.
  std::map<int, Eigen::Vector3d> explicit_targets;
  for (const auto& [vertex, position] : target.vertex_targets) explicit_targets[vertex] = position;
  auto displacement = [&](int v) -> Eigen::Vector3d {
    const Eigen::Vector3d x = seg.volume.V.row(v).transpose();
    const auto it = explicit_targets.find(v);
    return it == explicit_targets.end() ? Eigen::Vector3d(target.transform * x - x) : Eigen::Vector3d(it->second - x);
  };
  // The nearest triangle of the surface (the first of equals); p moves by the barycentric
  // interpolation of its corners' displacements at p's nearest point on it.
  double best = std::numeric_limits<double>::infinity();
  int nearest = -1;
  for (int f : surface.faces) {
    const double d = point_triangle_distance(p, seg.volume.V.row(seg.volume.F(f, 0)).transpose(),
                                             seg.volume.V.row(seg.volume.F(f, 1)).transpose(),
                                             seg.volume.V.row(seg.volume.F(f, 2)).transpose());
    if (d < best) {
      best = d;
      nearest = f;
    }
  }
  if (nearest < 0) return target.transform * p;
  const Eigen::Vector3i F = seg.volume.F.row(nearest).transpose();
  const Eigen::Vector3d w = closest_triangle_barycentric(p, seg.volume.V.row(F(0)).transpose(),
                                                         seg.volume.V.row(F(1)).transpose(),
                                                         seg.volume.V.row(F(2)).transpose());
  return p + w(0) * displacement(F(0)) + w(1) * displacement(F(1)) + w(2) * displacement(F(2));
}

std::vector<VertexConstraint> constrain_vertices(const HandleIndex& index, const DeformRequest& request) {
  std::map<int, VertexConstraint> by_vertex;
  for (std::size_t t = 0; t < request.targets.size(); ++t) {
    const SurfaceTarget& target = request.targets[t];
    const std::vector<int>& verts = index.surface_vertices[static_cast<std::size_t>(target.segment_index)]
                                                          [static_cast<std::size_t>(target.surface)];
    for (int v : verts) {
      VertexConstraint c;
      c.vertex = v;
      c.position = target_position(index, target, index.mesh.V.row(v).transpose());
      c.target = static_cast<int>(t);
      by_vertex[v] = c;
    }
  }
  std::vector<VertexConstraint> out;
  out.reserve(by_vertex.size());
  for (const auto& entry : by_vertex) out.push_back(entry.second);
  return out;
}

}  // namespace cohandle::deform
