#pragma once
// replace_component: HS19 §3 component reconstruction — a model's component replaced by the
// most similar component of the collection, aligned automatically (docs/applications.md).
#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cohandle/model/collection.h"
#include "cohandle/model/segmentation.h"

namespace cohandle {

/// HS19's component descriptor, in the shape's normalised frame: the area-weighted average of
/// the faces' unit normals and the three principal vectors of the area-weighted face centroids
/// (eigenvectors of their covariance scaled by the square root of their eigenvalue, largest
/// first, each signed so that its largest-magnitude coordinate is positive).
struct ComponentDescriptor {
  Eigen::Vector3d average_normal = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, 3> principal = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};

  /// The 12 numbers, average normal first.
  Eigen::Matrix<double, 12, 1> vector() const;
};

/// The descriptor of faces `faces` of `mesh`. Throws InputError when they have no area.
COHANDLE_EXPORT ComponentDescriptor component_descriptor(const Mesh& mesh, const std::vector<int>& faces);

/// Euclidean distance between the two 12-vectors.
COHANDLE_EXPORT double component_distance(const ComponentDescriptor& a, const ComponentDescriptor& b);

struct ComponentCandidate {
  std::string shape_id;
  double distance = 0.0;
};

struct ComponentReplacement {
  std::string shape_id;       ///< the model whose component is replaced
  std::string segment;        ///< the component: a segment name
  std::string donor;          ///< the model the replacement comes from
  double distance = 0.0;      ///< descriptor distance to the donor's component
  std::vector<ComponentCandidate> candidates;  ///< every model with the segment, nearest first
  double scale = 1.0;         ///< uniform scale applied to the donor's component (normalised frames)
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  ///< then this translation
  /// The new model in the shape's normalised frame: its other faces as they were, then the
  /// donor's component aligned (labels: the segment names of the faces).
  Mesh model;
  std::vector<int> face_segment;  ///< the new model's faces' segment ids
};

/// Replaces segment `segment` of shape `shape` by the same segment of the other model whose
/// component descriptor is nearest (ties: collection order). The donor's component is aligned
/// automatically: scaled uniformly so that its bounding-box diagonal is the replaced one's and
/// moved so that the box centres coincide. Throws InputError when the shape has no face of the
/// segment, no other model has it, or an index is out of range.
COHANDLE_EXPORT ComponentReplacement replace_component(const Collection& collection, const Segmentation& segmentation,
                                                       int shape, int segment);

}  // namespace cohandle
