// The whole components-creases pipeline on generated cars, whose part labels are removed
// before segmenting and used only to check the result.
#include <algorithm>
#include <map>
#include <set>

#include <gtest/gtest.h>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/segment/compatible_segmentation.h"

using namespace cohandle;

namespace {

const char* const kWheels[] = {"wheel-front-left", "wheel-front-right", "wheel-back-left", "wheel-back-right"};

struct Cars {
  Collection collection;
  std::vector<std::vector<std::string>> truth;  // per shape, the generator's part labels
};

Cars unlabelled_cars(int count = 6) {
  GenerateOptions g;
  g.family = "cars";
  g.count = count;
  g.seed = 7;
  g.threads = 1;
  Cars cars;
  cars.collection = generate_collection(g);
  for (Shape& shape : cars.collection.shapes) {
    cars.truth.push_back(shape.mesh.labels);
    shape.mesh.labels.clear();
  }
  return cars;
}

// The single segment holding every face labelled `part`, or -1 when the part is split or
// shares its segment with faces of other parts.
int segment_of_part(const ShapeSegmentation& s, const std::vector<std::string>& truth, const std::string& part) {
  std::set<int> ids;
  for (std::size_t f = 0; f < truth.size(); ++f) {
    if (truth[f] == part) ids.insert(s.face_segment[f]);
  }
  if (ids.size() != 1) return -1;
  for (std::size_t f = 0; f < truth.size(); ++f) {
    if (s.face_segment[f] == *ids.begin() && truth[f] != part) return -1;
  }
  return *ids.begin();
}

// "a-left-b" -> "a-right-b" and back; empty when there is no side token.
std::string other_side(const std::string& name) {
  for (const auto& [from, to] : {std::pair<std::string, std::string>{"-left", "-right"}, {"-right", "-left"}}) {
    const std::size_t at = name.find(from);
    if (at != std::string::npos) return name.substr(0, at) + to + name.substr(at + from.size());
  }
  return {};
}

}  // namespace

TEST(CompatibleSegmentation, finds_body_and_four_wheels_with_names_shared_across_cars) {
  const Cars cars = unlabelled_cars();
  const Segmentation seg = compatible_segmentation(cars.collection, {}, 2);
  ASSERT_EQ(seg.shapes.size(), cars.collection.shapes.size());
  std::map<std::string, std::set<std::string>> names_of_part;
  for (std::size_t s = 0; s < seg.shapes.size(); ++s) {
    SCOPED_TRACE(cars.collection.shapes[s].id);
    const ShapeSegmentation& shape = seg.shapes[s];
    EXPECT_EQ(shape.shape_id, cars.collection.shapes[s].id);
    ASSERT_EQ(shape.face_segment.size(), cars.truth[s].size());
    std::set<int> wheel_segments;
    for (const char* wheel : kWheels) {
      const int id = segment_of_part(shape, cars.truth[s], wheel);
      ASSERT_GE(id, 0) << wheel << " is not exactly one segment";
      wheel_segments.insert(id);
      names_of_part[wheel].insert(seg.segment_names[id]);
    }
    EXPECT_EQ(wheel_segments.size(), 4u);
    // The largest segment is the body, and it is made of body faces.
    std::map<int, int> faces_per_segment;
    for (int id : shape.face_segment) ++faces_per_segment[id];
    int largest = -1;
    for (std::size_t f = 0; f < shape.face_segment.size(); ++f) {
      if (cars.truth[s][f] != "body") continue;
      if (largest < 0 || faces_per_segment[shape.face_segment[f]] > faces_per_segment[largest]) {
        largest = shape.face_segment[f];
      }
    }
    ASSERT_GE(largest, 0);
    EXPECT_EQ(seg.segment_names[largest], "body");
  }
  for (const char* wheel : kWheels) {
    EXPECT_EQ(names_of_part[wheel].size(), 1u) << wheel << " has several names across the cars";
  }
  // Left and right wheels are symmetric pairs whose names differ only in the side token.
  const std::string fl = *names_of_part["wheel-front-left"].begin(), fr = *names_of_part["wheel-front-right"].begin();
  const std::string bl = *names_of_part["wheel-back-left"].begin(), br = *names_of_part["wheel-back-right"].begin();
  EXPECT_EQ(other_side(fl), fr);
  EXPECT_EQ(other_side(bl), br);
  EXPECT_NE(fl.find("front"), std::string::npos) << fl;
  EXPECT_NE(bl.find("back"), std::string::npos) << bl;
  std::set<std::pair<std::string, std::string>> pairs;
  for (const auto& [a, b] : seg.symmetric_pairs) pairs.insert({seg.segment_names[a], seg.segment_names[b]});
  EXPECT_TRUE(pairs.count({fl, fr})) << fl << " / " << fr;
  EXPECT_TRUE(pairs.count({bl, br})) << bl << " / " << br;
  // Names are unique.
  EXPECT_EQ(std::set<std::string>(seg.segment_names.begin(), seg.segment_names.end()).size(),
            seg.segment_names.size());
}

TEST(CompatibleSegmentation, does_not_depend_on_the_thread_count) {
  const Cars cars = unlabelled_cars(4);
  std::size_t calls = 0;
  const Segmentation one = compatible_segmentation(cars.collection, {}, 1, [&](std::size_t, std::size_t total) {
    ++calls;
    EXPECT_EQ(total, cars.collection.shapes.size());
  });
  EXPECT_EQ(calls, cars.collection.shapes.size());
  const Segmentation three = compatible_segmentation(cars.collection, {}, 3);
  EXPECT_EQ(one.segment_names, three.segment_names);
  EXPECT_EQ(one.symmetric_pairs, three.symmetric_pairs);
  ASSERT_EQ(one.shapes.size(), three.shapes.size());
  for (std::size_t s = 0; s < one.shapes.size(); ++s) EXPECT_EQ(one.shapes[s].face_segment, three.shapes[s].face_segment);
}

TEST(CompatibleSegmentation, names_the_shape_without_faces) {
  Cars cars = unlabelled_cars(3);
  cars.collection.shapes[2].mesh.F.resize(0, 3);
  try {
    compatible_segmentation(cars.collection, {}, 1);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(cars.collection.shapes[2].id), std::string::npos) << e.what();
  }
}
