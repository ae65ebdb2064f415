#pragma once
// Deformer: handle targets on a shape's abstraction -> the deformed original mesh (YK14 §5,
// HS19 §5.2).
//
// A deformer is prepared once per shape (meshing, stiffness, factorisations: everything that does
// not depend on the edit) and then answers edits with a solve only, so that dragging a handle is
// interactive (DESIGN.md, "Stages and their contracts").
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/deform_result.h"
#include "cohandle/model/edit.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/model/shape.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

/// Where one handle surface of the shape's abstraction must go. All positions are in the shape's
/// normalised frame (the frame of Shape::mesh and of the abstraction volumes).
struct SurfaceTarget {
  int segment_index = -1;  ///< index into Abstraction::segments (not the segment id)
  int surface = -1;        ///< index into SegmentAbstraction::surfaces
  /// UserEdited, Anchored or SystemSet: the surface goes where `transform` takes it in every case.
  /// An anchor keeps its pose, so its transform is the identity or, with the propagation's
  /// `anchor_holds: pose`, a scaling about the surface that carries its size change (the mirrored
  /// wheel following the edited wheel's radius). Untouched handles are not sent.
  HandleRole role = HandleRole::UserEdited;
  /// Maps the surface's current points to their targets (translation, rotation, scaling about
  /// the surface, a cylinder's radius and length: see propagate/ for how DOF changes become it).
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  /// Free-form edits: explicit targets for some vertices of the segment's volume (indices into
  /// SegmentAbstraction::volume.V); they override `transform` for those vertices.
  std::vector<std::pair<int, Eigen::Vector3d>> vertex_targets;
};

/// One edit's worth of targets. A volume vertex on several targeted surfaces takes the target of
/// the last of them in `targets` (the propagation never constrains two adjacent handles, and of two
/// user edits the later wins). Segments without targets keep their shape and place.
struct DeformRequest {
  std::vector<SurfaceTarget> targets;
  /// This edit continues the session's previous one (a drag in the editor): an iterative deformer
  /// may start from the previous result. Off (the pipeline's edits, each its own cache entry): the
  /// result must not depend on the edits the session made before.
  bool continues_previous = false;
};

/// A deformer prepared for one shape. Not thread-safe: one edit at a time per session; sessions
/// of different shapes may run concurrently.
class COHANDLE_EXPORT DeformSession {
 public:
  virtual ~DeformSession();
  /// The deformed original mesh for `request` (DeformResult::V has one row per vertex of
  /// Shape::mesh, in the normalised frame). Reuses every factorisation it can: a request that
  /// constrains the same volume vertices as the previous one costs a solve only. Throws
  /// InputError for targets naming a missing segment, surface or vertex, or non-finite targets.
  virtual DeformResult deform(const DeformRequest& request, const StageContext& context) = 0;
};

class COHANDLE_EXPORT Deformer : public Stage {
 public:
  ~Deformer() override;
  StageKind kind() const final { return StageKind::Deform; }

  /// Everything that does not depend on the edit, for one shape: `shape` (normalised frame), its
  /// segmentation (face_segment per face of shape.mesh, indexing `segment_names`) and its
  /// abstraction (one closed volume per present segment, with its surfaces). Throws InputError
  /// naming the shape and segment when a volume cannot be used (e.g. TetGen rejects it and it
  /// cannot be repaired). The session may keep pointers to none of the arguments: it copies what
  /// it needs.
  virtual std::unique_ptr<DeformSession> prepare(const Shape& shape, const ShapeSegmentation& segmentation,
                                                 const std::vector<std::string>& segment_names,
                                                 const Abstraction& abstraction, const StageContext& context) = 0;
};

}  // namespace cohandle
