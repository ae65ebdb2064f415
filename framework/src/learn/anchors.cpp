// YK14 §4.4 handle anchoring.
#include "cohandle/learn/anchors.h"

#include <algorithm>
#include <limits>
#include <map>
#include <tuple>

namespace cohandle {
namespace {

// Area-weighted mean of the surface centroids (plain mean when every area is zero).
Eigen::Vector3d segment_centroid(const SegmentAbstraction& seg) {
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero(), plain = Eigen::Vector3d::Zero();
  double area = 0.0;
  for (const Surface& s : seg.surfaces) {
    weighted += s.area * s.centroid;
    plain += s.centroid;
    area += s.area;
  }
  if (area > 0) return weighted / area;
  return seg.surfaces.empty() ? plain : Eigen::Vector3d(plain / static_cast<double>(seg.surfaces.size()));
}

}  // namespace

std::vector<int> symmetric_handle_pairs(const std::vector<Abstraction>& abstractions, const Segmentation& segmentation,
                                        const std::vector<Handle>& handles) {
  std::map<int, int> mirror;
  for (const auto& [a, b] : segmentation.symmetric_pairs) {
    if (a == b) continue;
    mirror[a] = b;
    mirror[b] = a;
  }
  std::map<std::tuple<int, int, int>, int> handle_of;  // (shape, segment index, surface) -> handle
  for (std::size_t h = 0; h < handles.size(); ++h) {
    for (const HandleInstance& inst : handles[h].instances) {
      handle_of[{inst.shape, inst.segment, inst.surface}] = static_cast<int>(h);
    }
  }
  std::vector<int> pair(handles.size(), -1);
  if (mirror.empty()) return pair;
  for (std::size_t h = 0; h < handles.size(); ++h) {
    std::map<int, int> votes;
    int cast = 0;
    for (const HandleInstance& inst : handles[h].instances) {
      const Abstraction& abstraction = abstractions[static_cast<std::size_t>(inst.shape)];
      const SegmentAbstraction& seg = abstraction.segments[static_cast<std::size_t>(inst.segment)];
      const auto partner_id = mirror.find(seg.segment);
      if (partner_id == mirror.end()) continue;
      int partner = -1;
      for (std::size_t k = 0; k < abstraction.segments.size(); ++k) {
        if (abstraction.segments[k].segment == partner_id->second) {
          partner = static_cast<int>(k);
          break;
        }
      }
      if (partner < 0) continue;
      const SegmentAbstraction& other = abstraction.segments[static_cast<std::size_t>(partner)];
      const Eigen::Vector3d c0 = segment_centroid(seg), c1 = segment_centroid(other);
      if ((c1 - c0).norm() < 1e-12 || other.surfaces.empty()) continue;
      // The mirror plane is the bisector of the two segments' centroids.
      const Eigen::Vector3d u = (c1 - c0).normalized(), mid = 0.5 * (c0 + c1);
      const Surface& s = seg.surfaces[static_cast<std::size_t>(inst.surface)];
      const Eigen::Vector3d x = s.centroid - 2.0 * (s.centroid - mid).dot(u) * u;
      const Eigen::Vector3d n = s.normal - 2.0 * s.normal.dot(u) * u;
      double size = 0.0;
      for (const Surface& t : other.surfaces) size = std::max(size, (t.centroid - c1).norm());
      if (!(size > 0)) size = 1.0;
      double best = std::numeric_limits<double>::infinity();
      int best_surface = -1;
      for (std::size_t k = 0; k < other.surfaces.size(); ++k) {
        const Surface& t = other.surfaces[k];
        const double score = (t.centroid - x).norm() / size + (t.normal - n).norm();
        if (score < best) {
          best = score;
          best_surface = static_cast<int>(k);
        }
      }
      const auto found = handle_of.find({inst.shape, partner, best_surface});
      if (found == handle_of.end()) continue;
      ++votes[found->second];
      ++cast;
    }
    int winner = -1, most = 0;
    for (const auto& [candidate, count] : votes) {
      if (count > most) {
        most = count;
        winner = candidate;
      }
    }
    if (winner >= 0 && winner != static_cast<int>(h) && 2 * most >= cast) pair[h] = winner;
  }
  return pair;
}

std::vector<int> choose_anchors(const std::vector<Handle>& handles) {
  std::vector<int> anchors(handles.size(), -1);
  for (std::size_t h = 0; h < handles.size(); ++h) {
    if (handles[h].symmetric_pair >= 0) {
      anchors[h] = handles[h].symmetric_pair;
      continue;
    }
    double farthest = -1.0;
    for (std::size_t k = 0; k < handles.size(); ++k) {
      if (k == h) continue;
      // YK14 uses [g, n] with g a normalised geodesic distance; the mean centroid in the
      // unit-diagonal box plays that part here (see docs/learning.md).
      const double d = (handles[k].centroid - handles[h].centroid).squaredNorm() +
                       (handles[k].normal - handles[h].normal).squaredNorm();
      if (d > farthest) {
        farthest = d;
        anchors[h] = static_cast<int>(k);
      }
    }
  }
  return anchors;
}

}  // namespace cohandle
