#pragma once
// transfer_labels: compatible segment names across a collection (YK14 §3: "the ones that have
// pedals should compatibly have the same segment label for their pedals").
//
// The model with the most segments (the first of them on a tie) seeds one group per segment.
// Every other model, in collection order, is assigned to the groups by minimum total
// descriptor distance (hungarian_assignment); a segment farther than `threshold` from its
// group starts a new group. A group's descriptor is the mean of its members'.
#include <string>
#include <utility>
#include <vector>

#include "cohandle/segment/segment_descriptor.h"

namespace cohandle {

struct COHANDLE_EXPORT LabelTransferOptions {
  /// Largest descriptor_distance between a segment and the group it joins, in (0, 10].
  double threshold = 0.3;

  bool is_valid(std::string* why) const;
};

/// What the transfer needs to know about one model.
struct ModelSegments {
  std::vector<SegmentDescriptor> segments;
  /// Mirrored segment pairs (a on the positive side of the mirror normal, b on the negative).
  std::vector<std::pair<int, int>> pairs;
  int mirror_axis = -1;                                ///< 0, 1, 2 when the mirror plane is axis-aligned, else -1
  Eigen::Vector3d box_extent = Eigen::Vector3d::Ones(); ///< the model's bounding-box extent
};

struct LabelTransfer {
  std::vector<std::vector<int>> segment_group;  ///< per model, per segment: group id
  std::vector<std::string> group_names;          ///< per group, unique
  /// Mirrored group pairs (positive side first), each group in at most one.
  std::vector<std::pair<int, int>> group_pairs;
};

/// Groups and names the segments of `models`. Group pairs are the pairs of groups whose members
/// are mirrored pairs in more than half of the models holding both. Names: the group of the
/// largest total area, when unpaired, is "body"; every other unpaired group or mirrored pair of
/// groups, in decreasing total area, is "part-<k>" (k from 1), followed by "-front" or "-back"
/// when the mean centroid lies beyond ±0.2 of the box along the longest axis other than the
/// mirror axis (positive = front), and, for paired groups, "-left" for the positive side of the
/// mirror axis and "-right" for the negative (the Kenney and generator convention, x = left).
/// Names of the two groups of a pair differ only in that token. Throws std::invalid_argument
/// for invalid options.
COHANDLE_EXPORT LabelTransfer transfer_labels(const std::vector<ModelSegments>& models,
                                              const LabelTransferOptions& options);

}  // namespace cohandle
