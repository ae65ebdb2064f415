#pragma once
// faces_by_segment: a shape's faces grouped by their segment, as abstractors need them.
#include <string>
#include <vector>

#include "cohandle/model/segmentation.h"
#include "cohandle/model/shape.h"

namespace cohandle {

/// result[s] lists, in increasing order, the faces of `shape` whose segment is s (one entry per
/// name in `segment_names`; empty for segments the shape lacks). Throws InputError, naming the
/// shape, when `segmentation` does not label every face or uses an index with no name.
COHANDLE_EXPORT std::vector<std::vector<int>> faces_by_segment(const Shape& shape,
                                                               const ShapeSegmentation& segmentation,
                                                               const std::vector<std::string>& segment_names);

}  // namespace cohandle
