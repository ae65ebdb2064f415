#include "cohandle/segment/transfer_labels.h"

#include <algorithm>
#include <map>
#include <numeric>
#include <stdexcept>

#include "cohandle/segment/hungarian_assignment.h"

namespace cohandle {

namespace {

// A group's centroid must lie this far (in box fractions, range ±0.5) from the centre along
// the longitudinal axis to be called front or back.
constexpr double kFrontBackOffset = 0.2;

struct Group {
  SegmentDescriptor sum;  // of the members' descriptors
  int members = 0;

  SegmentDescriptor mean() const {
    SegmentDescriptor d;
    d.centroid = sum.centroid / members;
    d.extent = sum.extent / members;
    d.area_share = sum.area_share / members;
    return d;
  }
  void add(const SegmentDescriptor& d) {
    sum.centroid += d.centroid;
    sum.extent += d.extent;
    sum.area_share += d.area_share;
    ++members;
  }
};

}  // namespace

bool LabelTransferOptions::is_valid(std::string* why) const {
  if (threshold > 0.0 && threshold <= 10.0) return true;
  if (why) *why = "transfer_threshold is " + std::to_string(threshold) + ", must be in (0, 10]";
  return false;
}

LabelTransfer transfer_labels(const std::vector<ModelSegments>& models, const LabelTransferOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) throw std::invalid_argument(why);
  LabelTransfer out;
  out.segment_group.resize(models.size());
  if (models.empty()) return out;

  std::size_t reference = 0;
  for (std::size_t m = 1; m < models.size(); ++m) {
    if (models[m].segments.size() > models[reference].segments.size()) reference = m;
  }
  std::vector<Group> groups;
  std::vector<std::size_t> order{reference};
  for (std::size_t m = 0; m < models.size(); ++m) {
    if (m != reference) order.push_back(m);
  }
  for (std::size_t m : order) {
    const std::vector<SegmentDescriptor>& segments = models[m].segments;
    std::vector<int>& assigned = out.segment_group[m];
    assigned.assign(segments.size(), -1);
    if (!groups.empty() && !segments.empty()) {
      Eigen::MatrixXd cost(static_cast<Eigen::Index>(segments.size()), static_cast<Eigen::Index>(groups.size()));
      std::vector<SegmentDescriptor> means;
      for (const Group& g : groups) means.push_back(g.mean());
      for (std::size_t s = 0; s < segments.size(); ++s) {
        for (std::size_t g = 0; g < groups.size(); ++g) {
          // Capping at the threshold makes every rejected match cost the same as starting a
          // new group, so the assignment never trades a good match for a hopeless one.
          cost(static_cast<Eigen::Index>(s), static_cast<Eigen::Index>(g)) =
              std::min(descriptor_distance(segments[s], means[g]), options.threshold);
        }
      }
      const std::vector<int> match = hungarian_assignment(cost);
      for (std::size_t s = 0; s < segments.size(); ++s) {
        if (match[s] >= 0 && descriptor_distance(segments[s], means[match[s]]) <= options.threshold) {
          assigned[s] = match[s];
        }
      }
    }
    for (std::size_t s = 0; s < segments.size(); ++s) {
      if (assigned[s] < 0) {
        assigned[s] = static_cast<int>(groups.size());
        groups.emplace_back();
      }
      groups[assigned[s]].add(segments[s]);
    }
  }
  const int group_count = static_cast<int>(groups.size());

  // Group pairs by majority vote of the models' own mirrored pairs.
  std::map<std::pair<int, int>, int> votes;     // unordered key (lo, hi)
  std::map<std::pair<int, int>, int> lo_first;  // of those, votes with the lower group on the positive side
  for (std::size_t m = 0; m < models.size(); ++m) {
    for (const auto& [a, b] : models[m].pairs) {
      const int ga = out.segment_group[m][a], gb = out.segment_group[m][b];
      const std::pair<int, int> key{std::min(ga, gb), std::max(ga, gb)};
      ++votes[key];
      if (ga < gb) ++lo_first[key];
    }
  }
  std::vector<std::pair<int, std::pair<int, int>>> ranked;
  for (const auto& [key, count] : votes) {
    int both = 0;
    for (std::size_t m = 0; m < models.size(); ++m) {
      const std::vector<int>& g = out.segment_group[m];
      if (std::count(g.begin(), g.end(), key.first) && std::count(g.begin(), g.end(), key.second)) ++both;
    }
    if (2 * count > both) ranked.push_back({count, key});
  }
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  std::vector<int> partner(group_count, -1);
  for (const auto& [count, key] : ranked) {
    if (partner[key.first] >= 0 || partner[key.second] >= 0) continue;
    partner[key.first] = key.second;
    partner[key.second] = key.first;
    const bool lo_positive = 2 * lo_first[key] >= count;
    out.group_pairs.emplace_back(lo_positive ? key.first : key.second, lo_positive ? key.second : key.first);
  }
  std::sort(out.group_pairs.begin(), out.group_pairs.end());
  std::vector<bool> positive_side(group_count, false);
  for (const auto& [a, b] : out.group_pairs) positive_side[a] = true;

  // Axes for the position tokens.
  int axis_votes[3] = {0, 0, 0};
  Eigen::Vector3d extent_sum = Eigen::Vector3d::Zero();
  for (const ModelSegments& model : models) {
    if (model.mirror_axis >= 0 && model.mirror_axis < 3) ++axis_votes[model.mirror_axis];
    extent_sum += model.box_extent;
  }
  int mirror_axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (axis_votes[k] > 0 && (mirror_axis < 0 || axis_votes[k] > axis_votes[mirror_axis])) mirror_axis = k;
  }
  int long_axis = -1;
  for (int k = 0; k < 3; ++k) {
    if (k != mirror_axis && (long_axis < 0 || extent_sum[k] > extent_sum[long_axis])) long_axis = k;
  }

  // Classes (an unpaired group, or a mirrored pair) in decreasing total area.
  std::vector<int> class_leader;  // lowest group id of the class
  for (int g = 0; g < group_count; ++g) {
    if (partner[g] < 0 || g < partner[g]) class_leader.push_back(g);
  }
  auto class_area = [&](int g) {
    double a = groups[g].sum.area_share;
    if (partner[g] >= 0) a += groups[partner[g]].sum.area_share;
    return a;
  };
  std::stable_sort(class_leader.begin(), class_leader.end(),
                   [&](int x, int y) { return class_area(x) > class_area(y); });
  out.group_names.assign(group_count, std::string());
  int k = 0;
  for (std::size_t c = 0; c < class_leader.size(); ++c) {
    const int leader = class_leader[c];
    std::string base;
    if (c == 0 && partner[leader] < 0) base = "body";
    else base = "part-" + std::to_string(++k);
    // One position for both groups of a pair, so that their names differ only in the side.
    double along = groups[leader].mean().centroid[long_axis];
    if (partner[leader] >= 0) along = 0.5 * (along + groups[partner[leader]].mean().centroid[long_axis]);
    if (base != "body") {
      if (along > kFrontBackOffset) base += "-front";
      else if (along < -kFrontBackOffset) base += "-back";
    }
    for (int g : {leader, partner[leader]}) {
      if (g < 0) continue;
      std::string name = base;
      if (partner[g] >= 0) name += positive_side[g] ? "-left" : "-right";
      out.group_names[g] = name;
    }
  }
  return out;
}

}  // namespace cohandle
