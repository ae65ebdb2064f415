#pragma once
// OutsideVertices: the original-mesh vertices outside every meshed volume follow the embedded
// ones by ARAP (YK14 §5 "Deformation propagation"; Sorkine & Alexa 2007).
#include <memory>
#include <vector>

#include "cohandle/geometry/arap.h"
#include "cohandle/model/mesh.h"

namespace cohandle::fem {

class OutsideVertices {
 public:
  /// `embedded[v]` says whether vertex v of `mesh` is embedded in a tetrahedron. The ARAP problem
  /// is the faces of `mesh` that touch a vertex outside, with their embedded vertices fixed, split
  /// into connected pieces, each factorised here, once. A piece with no embedded vertex (a part
  /// wholly outside every volume) keeps its rest pose. Throws what ArapSolver throws for a
  /// malformed mesh.
  OutsideVertices(const Mesh& mesh, const std::vector<char>& embedded, int iterations, int threads);
  ~OutsideVertices();

  /// Vertices outside every volume (referenced by a face).
  int count() const { return outside_; }

  /// Moves the outside vertices of `V` (#V x 3, the embedded vertices already at their new
  /// positions) by ARAP, piece by piece; a piece whose embedded vertices did not move stays at
  /// rest. The iterations start from the rest shape with every outside vertex displaced like its
  /// nearest embedded vertex (by edge hops), so a rigid translation is reproduced exactly and the
  /// answer depends on the edit only.
  void follow(MatrixX3d& V) const;

 private:
  struct Piece;  ///< one connected piece of the ARAP problem with its solver
  int outside_ = 0;
  std::vector<std::unique_ptr<Piece>> pieces_;
};

}  // namespace cohandle::fem
