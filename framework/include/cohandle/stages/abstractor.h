#pragma once
// Abstractor: one shape's segments -> closed volumes whose boundaries are typed surfaces
// (YK14 §4.1 "segment abstraction"); the surfaces are the future handles.
#include <string>
#include <vector>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/model/shape.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

class COHANDLE_EXPORT Abstractor : public Stage {
 public:
  ~Abstractor() override;
  StageKind kind() const final { return StageKind::Abstract; }

  /// Abstracts every segment present in `shape` (in the normalised frame of shape.mesh).
  /// `segmentation.face_segment` has one entry per face of shape.mesh, indexing
  /// `segment_names`. Returns one SegmentAbstraction per present segment, in increasing
  /// segment order, each with a closed, watertight, outward-oriented `volume` (valid TetGen
  /// input) and `surfaces` that partition the volume's faces. Every surface has its stable
  /// name "<segment>:<tag>", family, fitted parameters, samples, area, outward normal,
  /// centroid, PCA frame, `primitive` and `support_faces`.
  ///
  /// Called by the host for many shapes at once from different threads: must not modify
  /// shared state. Throws InputError for a segment that cannot be abstracted (e.g. no area).
  virtual Abstraction abstract(const Shape& shape, const ShapeSegmentation& segmentation,
                               const std::vector<std::string>& segment_names, const StageContext& context) = 0;
};

/// An Abstractor that works one segment at a time: `abstract` groups the shape's faces by
/// segment (faces_by_segment, with its input checks) and calls `abstract_segment` for every
/// segment the shape has, in increasing segment order.
class COHANDLE_EXPORT SegmentAbstractor : public Abstractor {
 public:
  ~SegmentAbstractor() override;
  Abstraction abstract(const Shape& shape, const ShapeSegmentation& segmentation,
                       const std::vector<std::string>& segment_names, const StageContext& context) final;

 protected:
  /// The abstraction of segment `segment` (named `name`) of `shape`, made of `faces` (indices
  /// into shape.mesh.F, non-empty). Same thread-safety rule as Abstractor::abstract.
  virtual SegmentAbstraction abstract_segment(const Shape& shape, int segment, const std::string& name,
                                              const std::vector<int>& faces, const StageContext& context) const = 0;
};

}  // namespace cohandle
