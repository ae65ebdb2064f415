#pragma once
// As-rigid-as-possible surface deformation (Sorkine & Alexa 2007) for the multi-part,
// non-manifold triangle meshes of man-made models, split into a precomputation (weights and
// factorisation, once per set of fixed vertices) and a solve (local/global iterations).
#include <memory>
#include <string>
#include <vector>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

struct COHANDLE_EXPORT ArapOptions {
  int max_iterations = 30;   ///< local/global iterations per solve; >= 1
  double tolerance = 1e-6;   ///< stop when the relative energy change falls below this; >= 0
  /// Threads for the local step and the right-hand side; <= 0 means all hardware threads. The
  /// result is the same for any count (every vertex writes only its own slot).
  int threads = 0;
  /// True when every field is in range; otherwise false with `why` (when not null) naming the
  /// field, its value and the bound.
  bool is_valid(std::string* why) const;
};

/// ARAP on `mesh` with the vertices `fixed` held at given positions. Cotangent weights (clamped to
/// be non-negative; a degenerate triangle contributes uniform weights), cells = one-ring of each
/// vertex over whatever faces it has, so non-manifold vertices and edges are fine. Connected parts
/// (by shared vertices) are solved independently; a part with no fixed vertex keeps its rest shape
/// and place. The global step's matrix is factorised once in the constructor (sparse Cholesky);
/// every solve() reuses it, whatever the targets, so a new ArapSolver is only needed for a new set
/// of fixed vertices, a new mesh or new options.
///
/// The energy is E = sum_i sum_{j in N(i)} w_ij |(p'_i - p'_j) - R_i (p_i - p_j)|^2 (Sorkine &
/// Alexa 2007, Eq. 7), in squared length units of the mesh. Faces that repeat a vertex are
/// ignored. solve() does not change the solver. docs/deformation.md ("ARAP core") has the details.
class COHANDLE_EXPORT ArapSolver {
 public:
  /// Throws InputError for an empty mesh, faces indexing missing vertices, non-finite vertices,
  /// a fixed vertex out of range or listed twice, or invalid options.
  ArapSolver(const Mesh& mesh, std::vector<int> fixed, const ArapOptions& options = {});
  ~ArapSolver();
  ArapSolver(ArapSolver&&) noexcept;
  ArapSolver& operator=(ArapSolver&&) noexcept;

  /// The fixed vertices, in the order the rows of solve()'s `fixed_positions` follow.
  const std::vector<int>& fixed() const;
  /// Vertices moved by the global step: those of parts with a fixed vertex, minus the fixed ones.
  int free_vertex_count() const;
  /// Connected parts of the mesh (by shared vertices; an unreferenced vertex is a part of its own).
  int part_count() const;
  /// Parts that contain at least one fixed vertex (the others keep their rest pose).
  int constrained_part_count() const;

  struct Result {
    MatrixX3d V;          ///< all vertex positions; fixed vertices exactly at their targets
    int iterations = 0;
    double energy = 0.0;  ///< ARAP energy at V
    bool converged = false;
  };

  /// Positions for every vertex, with fixed()[k] at row k of `fixed_positions` (#fixed x 3).
  /// Starts from `initial` (#V x 3) when given, else from the rest shape (rows of parts without a
  /// fixed vertex are ignored: those parts stay at rest). Iterates until the relative energy
  /// change is at most options.tolerance (converged), or options.max_iterations. Throws
  /// InputError for a size mismatch or non-finite targets or initial positions.
  Result solve(const MatrixX3d& fixed_positions, const MatrixX3d* initial = nullptr) const;

  /// As solve(), for callers that need the positions only (a drag): when the iterations reach
  /// options.max_iterations without converging, the last local step — which after the last global
  /// step only evaluates the energy — is skipped. V and iterations are exactly solve()'s; in that
  /// case `energy` is NaN and `converged` false. Throws what solve() throws.
  Result solve_positions(const MatrixX3d& fixed_positions, const MatrixX3d* initial = nullptr) const;

 private:
  Result run(const MatrixX3d& fixed_positions, const MatrixX3d* initial, bool last_energy) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cohandle
