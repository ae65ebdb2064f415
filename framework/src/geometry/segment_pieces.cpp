#include "cohandle/geometry/segment_pieces.h"

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>

#include "cohandle/geometry/face_set_moments.h"
#include "../core/disjoint_sets.h"

namespace cohandle {
using detail::find_root;

std::vector<std::vector<int>> segment_pieces(const MatrixX3d& V, const MatrixX3i& F, const std::vector<int>& faces,
                                             double min_area_share) {
  if (!(min_area_share > 0.0 && min_area_share <= 1.0)) {
    throw std::invalid_argument("segment_pieces: min_area_share must be in (0, 1]");
  }
  if (faces.empty()) throw std::invalid_argument("segment_pieces: no faces");
  // Union-find over the faces' positions in `faces`, through the first face seen at each vertex
  // index and at each vertex position.
  std::vector<int> parent(faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::map<int, int> by_index;
  std::map<std::array<double, 3>, int> by_position;
  auto join = [&](int a, int b) {
    const int ra = find_root(parent, a), rb = find_root(parent, b);
    if (ra != rb) parent[static_cast<std::size_t>(std::max(ra, rb))] = std::min(ra, rb);
  };
  for (std::size_t i = 0; i < faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      const int v = F(faces[i], k);
      const int self = static_cast<int>(i);
      const auto at_index = by_index.emplace(v, self);
      if (!at_index.second) join(self, at_index.first->second);
      const std::array<double, 3> p{V(v, 0), V(v, 1), V(v, 2)};
      const auto at_position = by_position.emplace(p, self);
      if (!at_position.second) join(self, at_position.first->second);
    }
  }
  std::map<int, std::vector<int>> members;  // root -> faces, roots in order of first face
  for (std::size_t i = 0; i < faces.size(); ++i) members[find_root(parent, static_cast<int>(i))].push_back(faces[i]);

  struct Component {
    std::vector<int> faces;
    double area = 0.0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  };
  std::vector<Component> components;
  double total = 0.0;
  for (auto& [root, list] : members) {
    std::sort(list.begin(), list.end());
    const FaceSetMoments m = face_set_moments(V, F, list);
    Component c;
    c.faces = std::move(list);
    c.area = m.area;
    c.centroid = m.area > 0.0 ? Eigen::Vector3d(m.area_centroid / m.area) : Eigen::Vector3d(V.row(F(c.faces[0], 0)).transpose());
    total += m.area;
    components.push_back(std::move(c));
  }
  std::stable_sort(components.begin(), components.end(), [](const Component& a, const Component& b) {
    if (a.area != b.area) return a.area > b.area;
    return a.faces.front() < b.faces.front();
  });
  std::vector<Component> pieces;
  std::vector<const Component*> small;
  for (const Component& c : components) {
    if (total > 0.0 && c.area >= min_area_share * total) {
      pieces.push_back(c);
    } else {
      small.push_back(&c);
    }
  }
  if (pieces.size() <= 1) {
    std::vector<int> all = faces;
    std::sort(all.begin(), all.end());
    return {all};
  }
  const std::size_t large = pieces.size();
  for (const Component* c : small) {
    std::size_t best = 0;
    double nearest = std::numeric_limits<double>::infinity();
    for (std::size_t p = 0; p < large; ++p) {
      const double d = (pieces[p].centroid - c->centroid).squaredNorm();
      if (d < nearest) {
        nearest = d;
        best = p;
      }
    }
    pieces[best].faces.insert(pieces[best].faces.end(), c->faces.begin(), c->faces.end());
  }
  std::vector<std::vector<int>> out;
  for (Component& p : pieces) {
    std::sort(p.faces.begin(), p.faces.end());
    out.push_back(std::move(p.faces));
  }
  return out;
}

}  // namespace cohandle
