#include "outside_vertices.h"


namespace cohandle::fem {

OutsideVertices::OutsideVertices(const Mesh& mesh, const std::vector<char>& embedded, int iterations, int threads) {
  const Eigen::Index nv = mesh.V.rows();
  std::vector<char> referenced(static_cast<std::size_t>(nv), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      referenced[static_cast<std::size_t>(mesh.F(f, k))] = 1;
    }
  }
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (referenced[static_cast<std::size_t>(v)] && !embedded[static_cast<std::size_t>(v)]) ++outside_;
  }
  if (outside_ == 0) return;

  // The ARAP problem is local: the faces that touch an outside vertex. Every other vertex is
  // embedded (fixed); farther faces would only change the rotations of fixed cells, at the cost of
  // more local steps.
  std::vector<char> keep_face(static_cast<std::size_t>(mesh.F.rows()), 0);
  std::vector<char> near(static_cast<std::size_t>(nv), 0);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) keep_face[static_cast<std::size_t>(f)] |= !embedded[static_cast<std::size_t>(mesh.F(f, k))];
    if (!keep_face[static_cast<std::size_t>(f)]) continue;
    for (int k = 0; k < 3; ++k) near[static_cast<std::size_t>(mesh.F(f, k))] = 1;
  }
  std::vector<int> full_to_sub(static_cast<std::size_t>(nv), -1);
  for (Eigen::Index v = 0; v < nv; ++v) {
    if (near[static_cast<std::size_t>(v)]) {
      full_to_sub[static_cast<std::size_t>(v)] = static_cast<int>(sub_to_full_.size());
      sub_to_full_.push_back(static_cast<int>(v));
    }
  }
  Mesh sub;
  sub.V.resize(static_cast<Eigen::Index>(sub_to_full_.size()), 3);
  for (std::size_t i = 0; i < sub_to_full_.size(); ++i) sub.V.row(static_cast<Eigen::Index>(i)) = mesh.V.row(sub_to_full_[i]);
  std::vector<Eigen::Vector3i> faces;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (!keep_face[static_cast<std::size_t>(f)]) continue;
    faces.emplace_back(full_to_sub[static_cast<std::size_t>(mesh.F(f, 0))], full_to_sub[static_cast<std::size_t>(mesh.F(f, 1))],
                       full_to_sub[static_cast<std::size_t>(mesh.F(f, 2))]);
  }
  sub.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (std::size_t f = 0; f < faces.size(); ++f) sub.F.row(static_cast<Eigen::Index>(f)) = faces[f].transpose();
  std::vector<int> fixed;
  for (std::size_t i = 0; i < sub_to_full_.size(); ++i) {
    if (embedded[static_cast<std::size_t>(sub_to_full_[i])]) fixed.push_back(static_cast<int>(i));
  }
  // Multi-source breadth-first search over the sub-mesh's edges from the fixed vertices.
  rest_ = sub.V;
  nearest_fixed_.assign(sub_to_full_.size(), -1);
  std::vector<std::vector<int>> neighbours(sub_to_full_.size());
  for (Eigen::Index f = 0; f < sub.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      neighbours[static_cast<std::size_t>(sub.F(f, k))].push_back(sub.F(f, (k + 1) % 3));
      neighbours[static_cast<std::size_t>(sub.F(f, (k + 1) % 3))].push_back(sub.F(f, k));
    }
  }
  std::vector<int> queue;
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    nearest_fixed_[static_cast<std::size_t>(fixed[k])] = static_cast<int>(k);
    queue.push_back(fixed[k]);
  }
  for (std::size_t head = 0; head < queue.size(); ++head) {
    const int v = queue[head];
    for (int u : neighbours[static_cast<std::size_t>(v)]) {
      if (nearest_fixed_[static_cast<std::size_t>(u)] >= 0) continue;
      nearest_fixed_[static_cast<std::size_t>(u)] = nearest_fixed_[static_cast<std::size_t>(v)];
      queue.push_back(u);
    }
  }
  ArapOptions options;
  options.max_iterations = iterations;
  options.threads = threads;
  solver_ = std::make_unique<ArapSolver>(sub, std::move(fixed), options);
}

OutsideVertices::~OutsideVertices() = default;

void OutsideVertices::follow(MatrixX3d& V) const {
  if (!solver_) return;
  const std::vector<int>& fixed = solver_->fixed();
  MatrixX3d targets(static_cast<Eigen::Index>(fixed.size()), 3);
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    targets.row(static_cast<Eigen::Index>(k)) = V.row(sub_to_full_[static_cast<std::size_t>(fixed[k])]);
  }
  MatrixX3d initial = rest_;
  for (Eigen::Index i = 0; i < initial.rows(); ++i) {
    const int k = nearest_fixed_[static_cast<std::size_t>(i)];
    if (k >= 0) initial.row(i) += targets.row(k) - rest_.row(fixed[static_cast<std::size_t>(k)]);
  }
  const ArapSolver::Result r = solver_->solve(targets, &initial);
  for (std::size_t i = 0; i < sub_to_full_.size(); ++i) V.row(sub_to_full_[i]) = r.V.row(static_cast<Eigen::Index>(i));
}

}  // namespace cohandle::fem
