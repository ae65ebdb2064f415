#pragma once
// Segmenter: collection -> per-face segment labels shared across the collection.
#include "cohandle/model/collection.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/stages/stage.h"

namespace cohandle {

class COHANDLE_EXPORT Segmenter : public Stage {
 public:
  ~Segmenter() override;
  StageKind kind() const final { return StageKind::Segment; }

  /// Returns one ShapeSegmentation per shape, in the collection's order, each with one segment
  /// per face. Throws InputError when the collection cannot be segmented by this method
  /// (e.g. a shape without labels for the given-labels segmenter).
  virtual Segmentation segment(const Collection& collection, const StageContext& context) = 0;
};

}  // namespace cohandle
