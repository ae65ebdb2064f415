#pragma once
// Geometry of one abstraction surface shared by the seed clustering and the features: its
// triangles, uniform samples on them and exact point-to-triangle distances.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cohandle/model/abstraction.h"

namespace cohandle::learn_internal {

/// A node of the bounding-box hierarchy over a surface's triangles.
struct TriangleNode {
  Eigen::AlignedBox3d box;
  int left = -1, right = -1;  ///< children, -1 for a leaf
  int begin = 0, end = 0;     ///< a leaf's range in SurfaceTriangles::order
};

/// The triangles of a surface, three corners each, with a bounding-box hierarchy for the
/// closest-point queries (node 0 is the root).
struct SurfaceTriangles {
  std::vector<Eigen::Vector3d> a, b, c;
  std::vector<double> area;
  double total_area = 0.0;
  std::vector<TriangleNode> nodes;
  std::vector<int> order;  ///< triangle indices, grouped by leaf
};

/// The triangles of `surface` (its `faces` into `segment.volume`), each corner mapped by
/// p -> (p - offset) ./ scale. Faces or vertices out of range are skipped.
SurfaceTriangles surface_triangles(const SegmentAbstraction& segment, const Surface& surface,
                                   const Eigen::Vector3d& offset, const Eigen::Vector3d& scale);

/// `count` points uniform by area on `triangles`, from a stream seeded with `stream_seed`
/// (mt19937_64 with our own transforms, so the points are the same on every platform).
/// Empty when the triangles have no area.
std::vector<Eigen::Vector3d> sample_triangles(const SurfaceTriangles& triangles, int count,
                                              std::uint64_t stream_seed);

/// Distance from `p` to the closest point of `triangles` (infinity when there are none).
double distance_to_triangles(const Eigen::Vector3d& p, const SurfaceTriangles& triangles);

/// A well-mixed 64-bit value of `x` (SplitMix64 finaliser) for deriving stream seeds.
std::uint64_t mix_seed(std::uint64_t x);

}  // namespace cohandle::learn_internal
