#include "outside_vertices.h"

#include <map>
#include <numeric>

namespace cohandle::fem {

namespace {

int find_root(std::vector<int>& parent, int v) {
  while (parent[static_cast<std::size_t>(v)] != v) {
    parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
    v = parent[static_cast<std::size_t>(v)];
  }
  return v;
}

}  // namespace

struct OutsideVertices::Piece {
  std::vector<int> full;            ///< piece vertex -> full-mesh vertex
  MatrixX3d rest;                   ///< rest positions of the piece's vertices
  std::vector<int> nearest_fixed;   ///< per piece vertex the row (in solver->fixed()) of its nearest fixed vertex, or -1
  std::unique_ptr<ArapSolver> solver;
};

OutsideVertices::OutsideVertices(const Mesh& mesh, const std::vector<char>& embedded, int iterations, int threads) {
  const Eigen::Index nv = mesh.V.rows();
  std::vector<char> referenced(static_cast<std::size_t>(nv), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) referenced[static_cast<std::size_t>(mesh.F(f, k))] = 1;
  }
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (referenced[static_cast<std::size_t>(v)] && !embedded[static_cast<std::size_t>(v)]) ++outside_;
  }
  if (outside_ == 0) return;

  // The ARAP problem is local: the faces that touch an outside vertex. Every other vertex is
  // embedded (fixed); farther faces would only change the rotations of fixed cells, at the cost of
  // more local steps. It is split into its connected pieces, so that an edit solves only the
  // pieces whose fixed vertices moved.
  std::vector<int> parent(static_cast<std::size_t>(nv));
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<Eigen::Index> kept;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    bool touches = false;
    for (int k = 0; k < 3; ++k) touches |= !embedded[static_cast<std::size_t>(mesh.F(f, k))];
    if (!touches) continue;
    kept.push_back(f);
    for (int k = 1; k < 3; ++k) {
      const int a = find_root(parent, mesh.F(f, 0)), b = find_root(parent, mesh.F(f, k));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  std::map<int, std::vector<Eigen::Index>> faces_of_root;  // ordered: deterministic pieces
  for (Eigen::Index f : kept) faces_of_root[find_root(parent, mesh.F(f, 0))].push_back(f);

  std::vector<int> local(static_cast<std::size_t>(nv), -1);
  for (const auto& [root, faces] : faces_of_root) {
    auto piece = std::make_unique<Piece>();
    Mesh sub;
    sub.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
    for (std::size_t i = 0; i < faces.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.F(faces[i], k);
        if (local[static_cast<std::size_t>(v)] < 0) {
          local[static_cast<std::size_t>(v)] = static_cast<int>(piece->full.size());
          piece->full.push_back(v);
        }
        sub.F(static_cast<Eigen::Index>(i), k) = local[static_cast<std::size_t>(v)];
      }
    }
    sub.V.resize(static_cast<Eigen::Index>(piece->full.size()), 3);
    std::vector<int> fixed;
    for (std::size_t i = 0; i < piece->full.size(); ++i) {
      sub.V.row(static_cast<Eigen::Index>(i)) = mesh.V.row(piece->full[i]);
      if (embedded[static_cast<std::size_t>(piece->full[i])]) fixed.push_back(static_cast<int>(i));
      local[static_cast<std::size_t>(piece->full[i])] = -1;
    }
    if (fixed.empty()) continue;  // wholly outside every volume: keeps its rest pose
    piece->rest = sub.V;
    // Multi-source breadth-first search over the piece's edges from its fixed vertices.
    piece->nearest_fixed.assign(piece->full.size(), -1);
    std::vector<std::vector<int>> neighbours(piece->full.size());
    for (Eigen::Index f = 0; f < sub.F.rows(); ++f) {
      for (int k = 0; k < 3; ++k) {
        neighbours[static_cast<std::size_t>(sub.F(f, k))].push_back(sub.F(f, (k + 1) % 3));
        neighbours[static_cast<std::size_t>(sub.F(f, (k + 1) % 3))].push_back(sub.F(f, k));
      }
    }
    std::vector<int> queue;
    for (std::size_t k = 0; k < fixed.size(); ++k) {
      piece->nearest_fixed[static_cast<std::size_t>(fixed[k])] = static_cast<int>(k);
      queue.push_back(fixed[k]);
    }
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const int v = queue[head];
      for (int u : neighbours[static_cast<std::size_t>(v)]) {
        if (piece->nearest_fixed[static_cast<std::size_t>(u)] >= 0) continue;
        piece->nearest_fixed[static_cast<std::size_t>(u)] = piece->nearest_fixed[static_cast<std::size_t>(v)];
        queue.push_back(u);
      }
    }
    ArapOptions options;
    options.max_iterations = iterations;
    options.threads = threads;
    piece->solver = std::make_unique<ArapSolver>(sub, std::move(fixed), options);
    pieces_.push_back(std::move(piece));
  }
}

OutsideVertices::~OutsideVertices() = default;

void OutsideVertices::follow(MatrixX3d& V) const {
  for (const auto& piece : pieces_) {
    const std::vector<int>& fixed = piece->solver->fixed();
    MatrixX3d targets(static_cast<Eigen::Index>(fixed.size()), 3);
    bool moved = false;
    for (std::size_t k = 0; k < fixed.size(); ++k) {
      targets.row(static_cast<Eigen::Index>(k)) = V.row(piece->full[static_cast<std::size_t>(fixed[k])]);
      moved |= targets.row(static_cast<Eigen::Index>(k)) != piece->rest.row(fixed[k]);
    }
    if (!moved) continue;  // its embedded vertices stayed, so it stays at rest
    MatrixX3d initial = piece->rest;
    for (Eigen::Index i = 0; i < initial.rows(); ++i) {
      const int k = piece->nearest_fixed[static_cast<std::size_t>(i)];
      if (k >= 0) initial.row(i) += targets.row(k) - piece->rest.row(fixed[static_cast<std::size_t>(k)]);
    }
    const ArapSolver::Result r = piece->solver->solve_positions(targets, &initial);  // the energy is not used
    for (std::size_t i = 0; i < piece->full.size(); ++i) V.row(piece->full[i]) = r.V.row(static_cast<Eigen::Index>(i));
  }
}

}  // namespace cohandle::fem
