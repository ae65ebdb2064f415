#pragma once
// compatible_segmentation: the components-creases segmenter on a whole collection. Each model
// is segmented into parts (segment_components_creases), its global reflective symmetry and
// mirrored segment pairs are found, and the segments are named compatibly across the
// collection (transfer_labels).
#include <cstddef>
#include <functional>
#include <string>

#include "cohandle/model/collection.h"
#include "cohandle/model/segmentation.h"
#include "cohandle/segment/components_creases.h"
#include "cohandle/segment/reflective_symmetry.h"
#include "cohandle/segment/transfer_labels.h"

namespace cohandle {

struct COHANDLE_EXPORT CompatibleSegmentationOptions {
  ComponentsCreasesOptions regions;
  SymmetryOptions symmetry;
  LabelTransferOptions transfer;

  bool is_valid(std::string* why) const;
};

/// One ShapeSegmentation per shape, in the collection's order; segment_names are the groups'
/// names and symmetric_pairs the mirrored group pairs (see transfer_labels). Per-shape work
/// runs on `threads` threads (<= 0: all cores) and the result does not depend on their number.
/// `progress` (may be empty; called from worker threads) gets (done, total) shapes.
/// Throws std::invalid_argument for invalid options and InputError (naming the shape's
/// source) for a shape without faces of positive area.
COHANDLE_EXPORT Segmentation compatible_segmentation(const Collection& collection,
                                                     const CompatibleSegmentationOptions& options, int threads,
                                                     const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace cohandle
