#pragma once
// Symmetric pairs and anchors of handles (YK14 §4.4, handle anchoring).
#include <vector>

#include "cohandle/model/abstraction.h"
#include "cohandle/model/handle_model.h"
#include "cohandle/model/segmentation.h"

namespace cohandle {

/// Per handle, the handle its instances map to under the segment mirror symmetries
/// (`segmentation.symmetric_pairs`): each instance on a mirrored segment is reflected through the
/// bisector plane of the two segments' centroids and votes for the handle of the closest surface of
/// the partner segment (centroid distance plus normal difference). The winner (most votes, ties to
/// the lower index) is the pair when it differs from the handle and has at least half the votes
/// cast; otherwise -1.
COHANDLE_EXPORT std::vector<int> symmetric_handle_pairs(const std::vector<Abstraction>& abstractions,
                                                        const Segmentation& segmentation,
                                                        const std::vector<Handle>& handles);

/// Per handle its anchor: `Handle::symmetric_pair` when set, else the handle farthest in
/// [centroid, normal] (6-D Euclidean, ties to the lower index); -1 when there is no other handle.
COHANDLE_EXPORT std::vector<int> choose_anchors(const std::vector<Handle>& handles);

}  // namespace cohandle
