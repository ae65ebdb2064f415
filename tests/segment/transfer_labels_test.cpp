#include <gtest/gtest.h>

#include "cohandle/segment/transfer_labels.h"

using namespace cohandle;

namespace {

SegmentDescriptor at(double x, double y, double z, double size, double area) {
  SegmentDescriptor d;
  d.centroid = {x, y, z};
  d.extent = Eigen::Vector3d::Constant(size);
  d.area_share = area;
  return d;
}

// A body and a mirrored pair of wheels at the front (+z), x = left.
ModelSegments car(bool reversed, bool with_roof) {
  ModelSegments m;
  m.segments = {at(0, 0.05, 0, 1, 0.7), at(0.4, -0.3, 0.35, 0.2, 0.05), at(-0.4, -0.3, 0.35, 0.2, 0.05)};
  m.pairs = {{1, 2}};
  if (reversed) {
    std::swap(m.segments[1], m.segments[2]);
    m.pairs = {{2, 1}};
  }
  if (with_roof) m.segments.push_back(at(0, 0.45, -0.1, 0.4, 0.1));
  m.mirror_axis = 0;
  m.box_extent = {1.8, 1.4, 4.4};
  return m;
}

}  // namespace

TEST(TransferLabels, corresponding_segments_get_the_same_name) {
  const LabelTransfer t = transfer_labels({car(false, false), car(true, true), car(false, false)}, {});
  ASSERT_EQ(t.group_names.size(), 4u);
  ASSERT_EQ(t.segment_group.size(), 3u);
  const auto& names = t.group_names;
  // The model with the most segments (the second) seeds the groups.
  EXPECT_EQ(names[t.segment_group[1][0]], "body");
  EXPECT_EQ(names[t.segment_group[1][2]], "part-1-front-left");
  EXPECT_EQ(names[t.segment_group[1][1]], "part-1-front-right");
  EXPECT_EQ(names[t.segment_group[1][3]], "part-2");
  for (int m : {0, 2}) {
    EXPECT_EQ(t.segment_group[m][0], t.segment_group[1][0]);
    EXPECT_EQ(t.segment_group[m][1], t.segment_group[1][2]);
    EXPECT_EQ(t.segment_group[m][2], t.segment_group[1][1]);
  }
  EXPECT_EQ(t.group_pairs, (std::vector<std::pair<int, int>>{{t.segment_group[1][2], t.segment_group[1][1]}}));
}

TEST(TransferLabels, a_segment_unlike_any_group_gets_a_new_name) {
  ModelSegments odd = car(false, false);
  odd.segments.push_back(at(0, -0.45, -0.45, 0.1, 0.01));  // a tow hook
  const LabelTransfer t = transfer_labels({car(false, true), odd}, {});
  EXPECT_EQ(t.group_names.size(), 5u);
  EXPECT_EQ(t.segment_group[1][3], 4);
  EXPECT_EQ(t.group_names[4], "part-3-back");
  LabelTransferOptions loose;
  loose.threshold = 10;
  EXPECT_EQ(transfer_labels({car(false, true), odd}, loose).group_names.size(), 4u);
}

TEST(TransferLabels, rejects_invalid_options) {
  LabelTransferOptions o;
  o.threshold = 0;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("transfer_threshold"), std::string::npos);
  EXPECT_THROW(transfer_labels({}, o), std::invalid_argument);
}
