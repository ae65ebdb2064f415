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
  ArapOptions options;
  options.max_iterations = iterations;
  options.threads = threads;
  solver_ = std::make_unique<ArapSolver>(sub, std::move(fixed), options);
}

OutsideVertices::~OutsideVertices() = default;

void OutsideVertices::follow(MatrixX3d& V) {
  if (!solver_) return;
  const std::vector<int>& fixed = solver_->fixed();
  MatrixX3d targets(static_cast<Eigen::Index>(fixed.size()), 3);
  for (std::size_t k = 0; k < fixed.size(); ++k) {
    targets.row(static_cast<Eigen::Index>(k)) = V.row(sub_to_full_[static_cast<std::size_t>(fixed[k])]);
  }
  // Warm start from the previous edit's answer: while dragging, the iterations stop early.
  const ArapSolver::Result r = solver_->solve(targets, last_.rows() > 0 ? &last_ : nullptr);
  last_ = r.V;
  for (std::size_t i = 0; i < sub_to_full_.size(); ++i) V.row(sub_to_full_[i]) = r.V.row(static_cast<Eigen::Index>(i));
}

}  // namespace cohandle::fem
