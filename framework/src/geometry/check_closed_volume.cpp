#include "cohandle/geometry/check_closed_volume.h"

#include <algorithm>
#include <array>
#include <map>
#include <set>
#include <utility>

#include <Eigen/Geometry>

namespace cohandle {

VolumeCheck check_closed_volume(const Mesh& mesh) {
  VolumeCheck out;
  auto fail = [&out](const std::string& problem) {
    if (out.problem.empty()) out.problem = problem;
  };
  const Eigen::Index nv = mesh.V.rows();
  const Eigen::Index nf = mesh.F.rows();
  if (nv == 0 || nf == 0) {
    fail("the mesh is empty");
    return out;
  }
  for (Eigen::Index f = 0; f < nf; ++f) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.F(f, k) < 0 || mesh.F(f, k) >= nv) {
        fail("face " + std::to_string(f) + " has a vertex index out of range");
        return out;
      }
    }
  }
  const double diagonal = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
  std::map<std::pair<int, int>, int> directed;
  std::set<std::array<int, 3>> seen;
  std::vector<bool> referenced(static_cast<std::size_t>(nv), false);
  for (Eigen::Index f = 0; f < nf; ++f) {
    const int a = mesh.F(f, 0);
    const int b = mesh.F(f, 1);
    const int c = mesh.F(f, 2);
    referenced[static_cast<std::size_t>(a)] = referenced[static_cast<std::size_t>(b)] =
        referenced[static_cast<std::size_t>(c)] = true;
    Eigen::Vector3d pa = mesh.V.row(a).transpose();
    Eigen::Vector3d pb = mesh.V.row(b).transpose();
    Eigen::Vector3d pc = mesh.V.row(c).transpose();
    const double area = 0.5 * (pb - pa).cross(pc - pa).norm();
    if (a == b || b == c || c == a || area <= 1e-12 * diagonal * diagonal) ++out.degenerate_faces;
    std::array<int, 3> key = {a, b, c};
    std::sort(key.begin(), key.end());
    if (!seen.insert(key).second) ++out.duplicate_faces;
    ++directed[{a, b}];
    ++directed[{b, c}];
    ++directed[{c, a}];
    // Signed volume of the tetrahedron (origin, a, b, c); the sum is the enclosed volume.
    out.signed_volume += pa.dot(pb.cross(pc)) / 6.0;
  }
  for (const auto& [edge, count] : directed) {
    if (count > 1) ++out.non_manifold_edges;
    if (directed.find({edge.second, edge.first}) == directed.end()) ++out.boundary_edges;
  }
  for (bool r : referenced) {
    if (!r) ++out.unreferenced_vertices;
  }
  if (out.boundary_edges > 0) fail(std::to_string(out.boundary_edges) + " edges have a face on one side only");
  if (out.non_manifold_edges > 0) {
    fail(std::to_string(out.non_manifold_edges) + " edges are used twice in the same direction");
  }
  if (out.degenerate_faces > 0) fail(std::to_string(out.degenerate_faces) + " faces are degenerate");
  if (out.duplicate_faces > 0) fail(std::to_string(out.duplicate_faces) + " faces repeat an earlier one");
  if (out.unreferenced_vertices > 0) fail(std::to_string(out.unreferenced_vertices) + " vertices are unused");
  if (out.problem.empty() && !(out.signed_volume > 0.0)) fail("the signed volume is not positive (inward faces)");
  out.ok = out.problem.empty();
  return out;
}

}  // namespace cohandle
