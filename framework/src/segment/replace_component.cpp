// HS19 §3: a component replaced by the most similar one of the collection.
#include "cohandle/segment/replace_component.h"

#include <algorithm>
#include <map>

#include <Eigen/Eigenvalues>

#include "cohandle/error.h"

namespace cohandle {

namespace {

std::vector<int> faces_of(const Segmentation& s, std::size_t shape, int segment) {
  std::vector<int> faces;
  const auto& labels = s.shapes[shape].face_segment;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    if (labels[f] == segment) faces.push_back(static_cast<int>(f));
  }
  return faces;
}

// Bounding box of the vertices used by `faces`.
std::pair<Eigen::Vector3d, Eigen::Vector3d> box_of(const Mesh& m, const std::vector<int>& faces) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (int f : faces) {
    for (int c = 0; c < 3; ++c) {
      const Eigen::Vector3d p = m.V.row(m.F(f, c)).transpose();
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  return {lo, hi};
}

}  // namespace

Eigen::Matrix<double, 12, 1> ComponentDescriptor::vector() const {
  Eigen::Matrix<double, 12, 1> v;
  v << average_normal, principal[0], principal[1], principal[2];
  return v;
}

ComponentDescriptor component_descriptor(const Mesh& mesh, const std::vector<int>& faces) {
  double area = 0.0;
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
  std::vector<std::pair<double, Eigen::Vector3d>> weighted;
  for (int f : faces) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose(), b = mesh.V.row(mesh.F(f, 1)).transpose(),
                          c = mesh.V.row(mesh.F(f, 2)).transpose();
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double face_area = 0.5 * cross.norm();
    if (!(face_area > 0)) continue;
    area += face_area;
    normal_sum += 0.5 * cross;  // area × unit normal
    const Eigen::Vector3d center = (a + b + c) / 3.0;
    centroid += face_area * center;
    weighted.emplace_back(face_area, center);
  }
  if (!(area > 0)) throw InputError("component descriptor: the component's faces have no area");
  centroid /= area;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& [w, p] : weighted) covariance += w * (p - centroid) * (p - centroid).transpose();
  covariance /= area;
  ComponentDescriptor d;
  d.average_normal = normal_sum / area;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(covariance);
  for (int k = 0; k < 3; ++k) {
    const int column = 2 - k;  // eigenvalues come in increasing order
    Eigen::Vector3d axis = eigen.eigenvectors().col(column);
    Eigen::Index largest = 0;
    axis.cwiseAbs().maxCoeff(&largest);
    if (axis(largest) < 0) axis = -axis;
    d.principal[static_cast<std::size_t>(k)] = axis * std::sqrt(std::max(0.0, eigen.eigenvalues()(column)));
  }
  return d;
}

double component_distance(const ComponentDescriptor& a, const ComponentDescriptor& b) {
  return (a.vector() - b.vector()).norm();
}

ComponentReplacement replace_component(const Collection& collection, const Segmentation& segmentation, int shape,
                                       int segment) {
  if (shape < 0 || static_cast<std::size_t>(shape) >= collection.shapes.size() ||
      segmentation.shapes.size() != collection.shapes.size()) {
    throw InputError("component replacement: shape index out of range");
  }
  if (segment < 0 || static_cast<std::size_t>(segment) >= segmentation.segment_names.size()) {
    throw InputError("component replacement: segment index out of range");
  }
  const std::string& name = segmentation.segment_names[static_cast<std::size_t>(segment)];
  const Shape& target = collection.shapes[static_cast<std::size_t>(shape)];
  const std::vector<int> own = faces_of(segmentation, static_cast<std::size_t>(shape), segment);
  if (own.empty()) {
    throw InputError("model '" + target.id + "' has no component '" + name + "' (no face of that segment) to replace");
  }
  const ComponentDescriptor descriptor = component_descriptor(target.mesh, own);
  ComponentReplacement r;
  r.shape_id = target.id;
  r.segment = name;
  int donor = -1;
  std::vector<int> donor_faces;
  for (std::size_t i = 0; i < collection.shapes.size(); ++i) {
    if (static_cast<int>(i) == shape) continue;
    const std::vector<int> faces = faces_of(segmentation, i, segment);
    if (faces.empty()) continue;
    ComponentDescriptor other;
    try {
      other = component_descriptor(collection.shapes[i].mesh, faces);
    } catch (const InputError&) {
      continue;  // a component without area describes nothing
    }
    const double distance = component_distance(descriptor, other);
    r.candidates.push_back({collection.shapes[i].id, distance});
    if (donor < 0 || distance < r.distance) {
      donor = static_cast<int>(i);
      r.distance = distance;
      donor_faces = faces;
    }
  }
  if (donor < 0) {
    throw InputError("no other model of the collection has a component '" + name + "' to replace that of model '" +
                     target.id + "' with");
  }
  std::stable_sort(r.candidates.begin(), r.candidates.end(),
                   [](const ComponentCandidate& a, const ComponentCandidate& b) { return a.distance < b.distance; });
  const Shape& source = collection.shapes[static_cast<std::size_t>(donor)];
  r.donor = source.id;
  // Alignment: the donor's box onto the replaced component's box, one scale for all axes.
  const auto [own_lo, own_hi] = box_of(target.mesh, own);
  const auto [donor_lo, donor_hi] = box_of(source.mesh, donor_faces);
  const double donor_diagonal = (donor_hi - donor_lo).norm();
  r.scale = donor_diagonal > 0 ? (own_hi - own_lo).norm() / donor_diagonal : 1.0;
  r.translation = 0.5 * (own_lo + own_hi) - r.scale * 0.5 * (donor_lo + donor_hi);

  // The new model: the target's vertices used by its other faces, then the donor component's.
  std::map<int, int> keep, take;
  std::vector<int> kept_faces;
  for (Eigen::Index f = 0; f < target.mesh.F.rows(); ++f) {
    if (segmentation.shapes[static_cast<std::size_t>(shape)].face_segment[static_cast<std::size_t>(f)] != segment) {
      kept_faces.push_back(static_cast<int>(f));
    }
  }
  for (int f : kept_faces) {
    for (int c = 0; c < 3; ++c) keep.emplace(target.mesh.F(f, c), 0);
  }
  for (int f : donor_faces) {
    for (int c = 0; c < 3; ++c) take.emplace(source.mesh.F(f, c), 0);
  }
  r.model.V.resize(static_cast<Eigen::Index>(keep.size() + take.size()), 3);
  Eigen::Index next = 0;
  for (auto& [old_index, new_index] : keep) {
    new_index = static_cast<int>(next);
    r.model.V.row(next++) = target.mesh.V.row(old_index);
  }
  for (auto& [old_index, new_index] : take) {
    new_index = static_cast<int>(next);
    r.model.V.row(next++) = (r.scale * source.mesh.V.row(old_index).transpose() + r.translation).transpose();
  }
  r.model.F.resize(static_cast<Eigen::Index>(kept_faces.size() + donor_faces.size()), 3);
  Eigen::Index row = 0;
  const auto& target_labels = segmentation.shapes[static_cast<std::size_t>(shape)].face_segment;
  for (int f : kept_faces) {
    for (int c = 0; c < 3; ++c) r.model.F(row, c) = keep.at(target.mesh.F(f, c));
    r.face_segment.push_back(target_labels[static_cast<std::size_t>(f)]);
    ++row;
  }
  for (int f : donor_faces) {
    for (int c = 0; c < 3; ++c) r.model.F(row, c) = take.at(source.mesh.F(f, c));
    r.face_segment.push_back(segment);
    ++row;
  }
  for (int s : r.face_segment) r.model.labels.push_back(segmentation.segment_names[static_cast<std::size_t>(s)]);
  return r;
}

}  // namespace cohandle
