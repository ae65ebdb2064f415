// The components-creases plugin through a PluginHost: its schema, and the real kenney cars
// with their OBJ groups removed (the groups are used only to check the result).
#include <map>
#include <memory>
#include <set>

#include <gtest/gtest.h>

#include "cohandle/io/mesh_io.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/segmenter.h"
#include "support/plugin_stages.h"
#include "support/build_paths.h"

using namespace cohandle;

namespace {

const char* const kWheels[] = {"wheel-front-left", "wheel-front-right", "wheel-back-left", "wheel-back-right"};
const char* const kKenneyCars[] = {"sedan", "police", "taxi", "race", "suv", "hatchback-sports", "van", "ambulance"};

PluginHost& host() { return test::build_plugin_host(); }

std::shared_ptr<Segmenter> segmenter(const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<Segmenter>(host(), StageKind::Segment, "components-creases", params);
}

}  // namespace

TEST(ComponentsCreasesPlugin, declares_its_parameters_with_ranges_and_units) {
  const StageInfo* info = host().find_stage(StageKind::Segment, "components-creases");
  ASSERT_NE(info, nullptr);
  for (const char* name : {"crease_angle_deg", "crease_edges", "min_segment_area", "weld_tolerance",
                           "symmetry_tolerance", "transfer_threshold"}) {
    EXPECT_NE(info->schema.find(name), nullptr) << name;
  }
  const ParamSpec* angle = info->schema.find("crease_angle_deg");
  ASSERT_NE(angle, nullptr);
  EXPECT_EQ(angle->unit, "deg");
  EXPECT_EQ(angle->max, 180.0);
  EXPECT_EQ(info->schema.find("crease_edges")->choices, (std::vector<std::string>{"concave", "all", "none"}));
}

TEST(ComponentsCreasesPlugin, invalid_parameters_fail_at_creation) {
  EXPECT_THROW(segmenter({{"crease_edges", "convex"}}), PluginError);
}

TEST(ComponentsCreasesPlugin, finds_and_pairs_the_four_wheels_of_kenney_cars) {
  Collection collection;
  collection.category = "cars";
  std::vector<std::vector<std::string>> truth;
  for (const char* name : kKenneyCars) {
    Shape shape;
    shape.id = name;
    shape.source = std::string(COHANDLE_SHARED_DATA_DIR) + "/kenney-cars/" + name + ".obj";
    shape.mesh = read_mesh(shape.source);
    shape.frame = normalize(shape.mesh);
    truth.push_back(shape.mesh.labels);
    shape.mesh.labels.clear();
    collection.shapes.push_back(std::move(shape));
  }
  StageContext context;
  context.threads = 2;
  const Segmentation seg = segmenter()->segment(collection, context);
  ASSERT_EQ(seg.shapes.size(), collection.shapes.size());
  std::set<std::pair<int, int>> pairs(seg.symmetric_pairs.begin(), seg.symmetric_pairs.end());
  for (std::size_t s = 0; s < seg.shapes.size(); ++s) {
    SCOPED_TRACE(collection.shapes[s].id);
    const std::vector<int>& ids = seg.shapes[s].face_segment;
    ASSERT_EQ(ids.size(), truth[s].size());
    std::map<std::string, int> wheel_segment;
    for (const char* wheel : kWheels) {
      std::set<int> found;
      for (std::size_t f = 0; f < ids.size(); ++f) {
        if (truth[s][f] == wheel) found.insert(ids[f]);
      }
      ASSERT_EQ(found.size(), 1u) << wheel << " is split";
      wheel_segment[wheel] = *found.begin();
      for (std::size_t f = 0; f < ids.size(); ++f) {
        if (ids[f] == wheel_segment[wheel]) {
          EXPECT_EQ(truth[s][f], wheel) << "face " << f;
        }
      }
    }
    EXPECT_EQ(std::set<int>({wheel_segment["wheel-front-left"], wheel_segment["wheel-front-right"],
                             wheel_segment["wheel-back-left"], wheel_segment["wheel-back-right"]})
                  .size(),
              4u);
    EXPECT_TRUE(pairs.count({wheel_segment["wheel-front-left"], wheel_segment["wheel-front-right"]}))
        << seg.segment_names[wheel_segment["wheel-front-left"]];
    EXPECT_TRUE(pairs.count({wheel_segment["wheel-back-left"], wheel_segment["wheel-back-right"]}))
        << seg.segment_names[wheel_segment["wheel-back-left"]];
  }
}
