#include "mesh_assembler.h"

#include <Eigen/Geometry>
#include <stdexcept>

namespace cohandle::generate_internal {

MeshAssembler::MeshAssembler(const std::vector<std::string>& surface_names) {
  for (std::size_t i = 0; i < surface_names.size(); ++i) ids_[surface_names[i]] = static_cast<int>(i);
}

int MeshAssembler::surface(const std::string& tag) const {
  auto it = ids_.find(part_ + ":" + tag);
  if (it == ids_.end())
    throw std::logic_error("generator: surface '" + part_ + ":" + tag + "' is not in the family table");
  return it->second;
}

void MeshAssembler::begin_part(const std::string& label) { part_ = label; }

int MeshAssembler::add_vertex(const Eigen::Vector3d& p) {
  V_.push_back(p);
  return static_cast<int>(V_.size()) - 1;
}

void MeshAssembler::add_face(int a, int b, int c, int surface) {
  F_.emplace_back(a, b, c);
  labels_.push_back(part_);
  surfaces_.push_back(surface);
}

void MeshAssembler::close_end(const std::vector<int>& boundary, const GridEnd& end, GridRegion region, bool reverse,
                              const FaceTagger& tag) {
  const int n = static_cast<int>(boundary.size());
  auto face = [&](int a, int b, int c, int band, int around) {
    const Eigen::Vector3d centroid = (V_[a] + V_[b] + V_[c]) / 3.0;
    const int id = tag(region, band, around, centroid);
    if (reverse)
      add_face(a, c, b, id);
    else
      add_face(a, b, c, id);
  };
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : boundary) centre += V_[v];
  centre /= n;
  std::vector<int> outer = boundary;
  if (end.kind == GridEnd::Kind::Cap) {
    // Concentric rings keep cap triangles well shaped as the tessellation gets finer.
    for (int k = 1; k <= end.cap_rings; ++k) {
      const double t = 1.0 - static_cast<double>(k) / (end.cap_rings + 1);
      std::vector<int> inner(n);
      for (int j = 0; j < n; ++j) inner[j] = add_vertex(centre + t * (V_[boundary[j]] - centre));
      for (int j = 0; j < n; ++j) {
        const int j1 = (j + 1) % n;
        face(outer[j], outer[j1], inner[j1], k - 1, j);
        face(outer[j], inner[j1], inner[j], k - 1, j);
      }
      outer = inner;
    }
  }
  const int apex = add_vertex(end.kind == GridEnd::Kind::Pole ? end.pole : centre);
  const int band = end.kind == GridEnd::Kind::Pole ? 0 : end.cap_rings;
  for (int j = 0; j < n; ++j) face(outer[j], outer[(j + 1) % n], apex, band, j);
}

void MeshAssembler::add_grid(const std::vector<Ring>& rings, bool loop, const GridEnd& start, const GridEnd& finish,
                             const FaceTagger& tag) {
  const std::size_t first_face = F_.size();
  const int m = static_cast<int>(rings.size());
  const int n = static_cast<int>(rings.front().size());
  std::vector<std::vector<int>> ids(m, std::vector<int>(n));
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < n; ++j) ids[i][j] = add_vertex(rings[i][j]);
  }
  const int bands = loop ? m : m - 1;
  for (int i = 0; i < bands; ++i) {
    const int i1 = (i + 1) % m;
    for (int j = 0; j < n; ++j) {
      const int j1 = (j + 1) % n;
      const int a = ids[i][j], b = ids[i][j1], c = ids[i1][j1], d = ids[i1][j];
      // Split each quad along its shorter diagonal: fewer slivers on strongly curved grids.
      const bool ac = (V_[a] - V_[c]).squaredNorm() <= (V_[b] - V_[d]).squaredNorm();
      const Eigen::Vector3d centroid = 0.25 * (V_[a] + V_[b] + V_[c] + V_[d]);
      const int id = tag(GridRegion::Side, i, j, centroid);
      if (ac) {
        add_face(a, b, c, id);
        add_face(a, c, d, id);
      } else {
        add_face(a, b, d, id);
        add_face(b, c, d, id);
      }
    }
  }
  if (!loop) {
    // The start closure is traversed against the ring order so that both ends turn the same
    // way as the side; the orientation check below makes the whole primitive outward.
    close_end(ids.front(), start, GridRegion::Start, true, tag);
    close_end(ids.back(), finish, GridRegion::Finish, false, tag);
  }
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  for (int i = 0; i < m; ++i) origin += rings[i][0];
  origin /= m;
  double volume = 0.0;
  for (std::size_t f = first_face; f < F_.size(); ++f) {
    volume += (V_[F_[f][0]] - origin).dot((V_[F_[f][1]] - origin).cross(V_[F_[f][2]] - origin));
  }
  if (volume < 0.0) {
    for (std::size_t f = first_face; f < F_.size(); ++f) std::swap(F_[f][1], F_[f][2]);
  }
}

Mesh MeshAssembler::finish(std::vector<int>* face_surface) const {
  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(V_.size()), 3);
  for (std::size_t i = 0; i < V_.size(); ++i) mesh.V.row(static_cast<Eigen::Index>(i)) = V_[i].transpose();
  mesh.F.resize(static_cast<Eigen::Index>(F_.size()), 3);
  for (std::size_t f = 0; f < F_.size(); ++f) mesh.F.row(static_cast<Eigen::Index>(f)) = F_[f].transpose();
  mesh.labels = labels_;
  if (face_surface != nullptr) *face_surface = surfaces_;
  return mesh;
}

}  // namespace cohandle::generate_internal
