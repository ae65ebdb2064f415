#pragma once
// MeshAssembler: collects the closed primitives of a generated model, part by part, with the
// ground-truth surface id of every face.
#include <Eigen/Core>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "cohandle/model/mesh.h"

namespace cohandle::generate_internal {

using Ring = std::vector<Eigen::Vector3d>;

/// Where a face of a grid lies: between two rings (`Side`) or in the closure of the first or
/// last ring (`Start`, `Finish`).
enum class GridRegion { Side, Start, Finish };

/// How a grid's first or last ring is closed.
struct GridEnd {
  enum class Kind { Pole, Cap };
  Kind kind = Kind::Cap;
  Eigen::Vector3d pole = Eigen::Vector3d::Zero();  ///< the apex, for Kind::Pole
  int cap_rings = 1;  ///< concentric rings between the boundary and the centre, for Kind::Cap (>= 0)

  static GridEnd at_pole(const Eigen::Vector3d& p) { return {Kind::Pole, p, 0}; }
  static GridEnd flat_cap(int rings) { return {Kind::Cap, Eigen::Vector3d::Zero(), rings}; }
};

/// Surface id of a face. `band`: the ring gap (Side) or cap ring (Start/Finish) it lies in;
/// `around`: index of its first ring point; `centroid`: its centre.
using FaceTagger = std::function<int(GridRegion region, int band, int around, const Eigen::Vector3d& centroid)>;

class MeshAssembler {
 public:
  /// `surface_names` is the family's fixed surface table (id = index).
  explicit MeshAssembler(const std::vector<std::string>& surface_names);

  /// Id of "<part>:<tag>" for the current part. Throws std::logic_error when the family table
  /// lacks it (a bug in the family definition, not an input problem).
  int surface(const std::string& tag) const;

  /// Faces added from now on carry this part label.
  void begin_part(const std::string& label);

  /// Adds the closed surface spanned by `rings` (m rings of n >= 3 points each, the points of
  /// every ring in the same rotational order). With `loop` the last ring connects back to the
  /// first (a torus) and the ends are ignored; otherwise `start` and `finish` close the first
  /// and last ring. The faces are oriented outward (positive enclosed volume).
  void add_grid(const std::vector<Ring>& rings, bool loop, const GridEnd& start, const GridEnd& finish,
                const FaceTagger& tag);

  std::size_t vertex_count() const { return V_.size(); }

  /// The model; `face_surface` (may be null) receives #F surface ids.
  Mesh finish(std::vector<int>* face_surface) const;

 private:
  int add_vertex(const Eigen::Vector3d& p);
  void add_face(int a, int b, int c, int surface);
  void close_end(const std::vector<int>& boundary, const GridEnd& end, GridRegion region, bool reverse,
                 const FaceTagger& tag);

  std::map<std::string, int> ids_;
  std::string part_;
  std::vector<Eigen::Vector3d> V_;
  std::vector<Eigen::Vector3i> F_;
  std::vector<std::string> labels_;
  std::vector<int> surfaces_;
};

}  // namespace cohandle::generate_internal
