#include "cohandle/learn/surface_truth.h"

#include <algorithm>
#include <map>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>

#include "cohandle/error.h"

namespace cohandle {

namespace {

// Per reference: the leading truth id, its area, the runner-up's area and the total support area.
struct TruthVote {
  int id = -1;
  double best = 0;
  double second = 0;
  double total = 0;
};

std::vector<TruthVote> vote(const Collection& collection, const std::vector<Abstraction>& abstractions,
                            const std::vector<SurfaceRef>& refs) {
  if (!collection.truth) throw InputError("surface truth needs a collection with ground truth (a generated one)");
  const GroundTruth& truth = *collection.truth;
  std::vector<TruthVote> votes(refs.size());
  for (std::size_t k = 0; k < refs.size(); ++k) {
    const SurfaceRef& r = refs[k];
    const auto shape_index = static_cast<std::size_t>(r.shape);
    if (r.shape < 0 || shape_index >= collection.shapes.size() || shape_index >= abstractions.size() ||
        shape_index >= truth.models.size() || r.segment < 0 ||
        static_cast<std::size_t>(r.segment) >= abstractions[shape_index].segments.size() || r.surface < 0 ||
        static_cast<std::size_t>(r.surface) >=
            abstractions[shape_index].segments[static_cast<std::size_t>(r.segment)].surfaces.size()) {
      throw InputError("surface reference " + std::to_string(k) + " names no surface");
    }
    const Shape& shape = collection.shapes[shape_index];
    const auto& face_surface = truth.models[shape_index].face_surface;
    const Surface& s = abstractions[shape_index]
                           .segments[static_cast<std::size_t>(r.segment)]
                           .surfaces[static_cast<std::size_t>(r.surface)];
    std::map<int, double> weight;
    for (int f : s.support_faces) {
      if (f < 0 || f >= shape.mesh.F.rows() || static_cast<std::size_t>(f) >= face_surface.size()) {
        throw InputError("support face " + std::to_string(f) + " of shape '" + shape.id + "' has no truth id");
      }
      const Eigen::Vector3d a = shape.mesh.V.row(shape.mesh.F(f, 0)), b = shape.mesh.V.row(shape.mesh.F(f, 1)),
                            c = shape.mesh.V.row(shape.mesh.F(f, 2));
      weight[face_surface[static_cast<std::size_t>(f)]] += 0.5 * (b - a).cross(c - a).norm();
    }
    // Strictly greater keeps the lowest id on ties: the map iterates in increasing id.
    TruthVote& v = votes[k];
    double best = -1;
    for (const auto& [id, w] : weight) {
      v.total += w;
      if (w > best) {
        v.second = std::max(v.second, std::max(best, 0.0));
        best = w;
        v.id = id;
      } else {
        v.second = std::max(v.second, w);
      }
    }
    v.best = std::max(best, 0.0);
  }
  return votes;
}

}  // namespace

std::vector<int> surface_truth_ids(const Collection& collection, const std::vector<Abstraction>& abstractions,
                                   const std::vector<SurfaceRef>& refs) {
  std::vector<TruthVote> votes = vote(collection, abstractions, refs);
  std::vector<int> ids(votes.size());
  for (std::size_t k = 0; k < votes.size(); ++k) ids[k] = votes[k].id;
  return ids;
}

std::vector<int> surface_truth_classes(const Collection& collection, const std::vector<Abstraction>& abstractions,
                                       const std::vector<SurfaceRef>& refs, double margin) {
  std::vector<TruthVote> votes = vote(collection, abstractions, refs);
  std::vector<int> classes(votes.size(), -1);
  std::map<std::pair<int, std::string>, int> class_ids;
  for (std::size_t k = 0; k < votes.size(); ++k) {
    const TruthVote& v = votes[k];
    if (v.id < 0 || !(v.total > 0) || v.best - v.second < margin * v.total) continue;
    const Surface& s = abstractions[static_cast<std::size_t>(refs[k].shape)]
                           .segments[static_cast<std::size_t>(refs[k].segment)]
                           .surfaces[static_cast<std::size_t>(refs[k].surface)];
    const std::size_t colon = s.name.rfind(':');
    const std::string tag = colon == std::string::npos ? std::string() : s.name.substr(colon + 1);
    classes[k] = class_ids.emplace(std::make_pair(v.id, tag), static_cast<int>(class_ids.size())).first->second;
  }
  return classes;
}

std::map<Dof, double> truth_surface_dofs(const Mesh& mesh, const std::vector<int>& face_surface, int surface) {
  if (face_surface.size() != static_cast<std::size_t>(mesh.F.rows())) {
    throw InputError("truth surface DOFs: " + std::to_string(face_surface.size()) + " surface ids for " +
                     std::to_string(mesh.F.rows()) + " faces");
  }
  std::vector<int> vertices;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (face_surface[static_cast<std::size_t>(f)] != surface) continue;
    for (int k = 0; k < 3; ++k) vertices.push_back(mesh.F(f, k));
  }
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  std::map<Dof, double> out;
  if (vertices.size() < 3) return out;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo, mean = Eigen::Vector3d::Zero();
  for (int v : vertices) {
    const Eigen::Vector3d p = mesh.V.row(v).transpose();
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    mean += p;
  }
  mean /= static_cast<double>(vertices.size());
  const Eigen::Vector3d centre = 0.5 * (lo + hi), span = hi - lo;
  out[Dof::Tx] = centre.x();
  out[Dof::Ty] = centre.y();
  out[Dof::Tz] = centre.z();
  out[Dof::Sx] = span.x();
  out[Dof::Sy] = span.y();
  out[Dof::Sz] = span.z();
  // The cylinder: its axis is the direction the side's normals are all perpendicular to (the
  // weakest direction of their area-weighted scatter), its radius a least-squares circle through
  // the side's vertices projected across the axis (an arch is a part of a circle).
  std::vector<std::pair<Eigen::Index, Eigen::Vector3d>> faces;  // the surface's faces, unit normals
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (face_surface[static_cast<std::size_t>(f)] != surface) continue;
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);  // twice the area, times the unit normal
    if (n.norm() > 0) scatter += n * n.transpose() / n.norm();
    faces.emplace_back(f, n.normalized());
  }
  const Eigen::Vector3d axis = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  const Eigen::Vector3d u = axis.unitOrthogonal(), w = axis.cross(u);
  std::vector<int> side;
  for (const auto& [f, n] : faces) {
    if (std::abs(n.dot(axis)) > 0.5) continue;
    for (int k = 0; k < 3; ++k) side.push_back(mesh.F(f, k));
  }
  std::sort(side.begin(), side.end());
  side.erase(std::unique(side.begin(), side.end()), side.end());
  if (side.size() >= 3) {
    Eigen::MatrixXd A(static_cast<Eigen::Index>(side.size()), 3);
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(side.size()));
    double t_lo = 1e300, t_hi = -1e300;
    for (std::size_t k = 0; k < side.size(); ++k) {
      const Eigen::Vector3d d = mesh.V.row(side[k]).transpose() - mean;
      const double x = d.dot(u), y = d.dot(w), t = d.dot(axis);
      A.row(static_cast<Eigen::Index>(k)) << 2 * x, 2 * y, 1.0;
      rhs(static_cast<Eigen::Index>(k)) = x * x + y * y;
      t_lo = std::min(t_lo, t);
      t_hi = std::max(t_hi, t);
    }
    const Eigen::Vector3d circle = A.colPivHouseholderQr().solve(rhs);
    out[Dof::R] = std::sqrt(std::max(0.0, circle(2) + circle(0) * circle(0) + circle(1) * circle(1)));
    out[Dof::L] = t_hi - t_lo;
  }
  return out;
}

}  // namespace cohandle
