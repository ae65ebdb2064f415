#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <set>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/geometry/check_closed_volume.h"
#include "cohandle/geometry/primitive_mesh.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/abstractor.h"
#include "support/plugin_stages.h"

using namespace cohandle;

namespace {

PluginHost& host() { return test::build_plugin_host("libcohandle-wrap-regions.so"); }

std::shared_ptr<Abstractor> make_abstractor(const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<Abstractor>(host(), StageKind::Abstract, "wrap-regions", params);
}

StageContext context(unsigned long long seed = 1) {
  StageContext c;
  c.seed = seed;
  return c;
}

struct Labelled {
  Shape shape;
  ShapeSegmentation segmentation;
  std::vector<std::string> names;
};

// Segments from the mesh's labels, names sorted (as the given-labels segmenter does).
Labelled segment_by_labels(Shape shape) {
  Labelled out;
  std::set<std::string> names(shape.mesh.labels.begin(), shape.mesh.labels.end());
  out.names.assign(names.begin(), names.end());
  out.segmentation.shape_id = shape.id;
  for (const std::string& label : shape.mesh.labels) {
    out.segmentation.face_segment.push_back(
        static_cast<int>(std::lower_bound(out.names.begin(), out.names.end(), label) - out.names.begin()));
  }
  out.shape = std::move(shape);
  return out;
}

void append(Mesh& mesh, const Mesh& part, const std::string& label) {
  const Eigen::Index v0 = mesh.V.rows();
  const Eigen::Index f0 = mesh.F.rows();
  mesh.V.conservativeResize(v0 + part.V.rows(), 3);
  mesh.V.bottomRows(part.V.rows()) = part.V;
  mesh.F.conservativeResize(f0 + part.F.rows(), 3);
  mesh.F.bottomRows(part.F.rows()) = (part.F.array() + static_cast<int>(v0)).matrix();
  mesh.labels.insert(mesh.labels.end(), static_cast<std::size_t>(part.F.rows()), label);
}

Labelled single(const std::string& id, const std::vector<Mesh>& parts, const std::string& label) {
  Shape shape;
  shape.id = id;
  shape.source = "generated:test";
  for (const Mesh& part : parts) append(shape.mesh, part, label);
  return segment_by_labels(std::move(shape));
}

Mesh box(const Eigen::Vector3d& center, const Eigen::Vector3d& half) {
  OrientedBox b;
  b.center = center;
  b.half_extents = half;
  return box_mesh(b).mesh;
}

int count_family(const SegmentAbstraction& s, SurfaceFamily family) {
  return static_cast<int>(std::count_if(s.surfaces.begin(), s.surfaces.end(),
                                        [&](const Surface& x) { return x.family == family; }));
}

// The contract of every abstraction.
void expect_valid(const Abstraction& a, const Labelled& l) {
  EXPECT_EQ(a.shape_id, l.shape.id);
  std::set<int> support;
  for (const SegmentAbstraction& s : a.segments) {
    const std::string& segment = l.names[static_cast<std::size_t>(s.segment)];
    const VolumeCheck check = check_closed_volume(s.volume);
    EXPECT_TRUE(check.ok) << segment << ": " << check.problem;
    EXPECT_GE(s.coverage, 0.95) << segment;
    std::vector<int> covered;
    std::set<std::string> names;
    for (const Surface& surface : s.surfaces) {
      EXPECT_TRUE(names.insert(surface.name).second) << "repeated name " << surface.name;
      EXPECT_EQ(surface.name.rfind(segment + ":", 0), 0u) << surface.name;
      EXPECT_EQ(surface.segment, s.segment);
      EXPECT_EQ(surface.primitive, "wrap");
      EXPECT_GT(surface.area, 0.0);
      EXPECT_GE(surface.samples.rows(), 16);
      EXPECT_NEAR(surface.pca_frame.determinant(), 1.0, 1e-9);
      covered.insert(covered.end(), surface.faces.begin(), surface.faces.end());
      for (int f : surface.support_faces) {
        EXPECT_EQ(l.segmentation.face_segment[static_cast<std::size_t>(f)], s.segment);
        EXPECT_TRUE(support.insert(f).second);
      }
      switch (surface.family) {
        case SurfaceFamily::Plane: {
          ASSERT_EQ(surface.parameters.size(), 4u);
          const Eigen::Vector3d n(surface.parameters[0], surface.parameters[1], surface.parameters[2]);
          EXPECT_NEAR(n.norm(), 1.0, 1e-9);
          EXPECT_GT(n.dot(surface.normal), 0.0) << surface.name;
          break;
        }
        case SurfaceFamily::Sphere: EXPECT_EQ(surface.parameters.size(), 4u); break;
        case SurfaceFamily::Cylinder: EXPECT_EQ(surface.parameters.size(), 8u); break;
        case SurfaceFamily::FreeForm: EXPECT_TRUE(surface.parameters.empty()); break;
      }
    }
    std::sort(covered.begin(), covered.end());
    ASSERT_EQ(covered.size(), static_cast<std::size_t>(s.volume.F.rows())) << segment;
    for (std::size_t i = 0; i < covered.size(); ++i) EXPECT_EQ(covered[i], static_cast<int>(i));
  }
  int segment_faces = 0;
  for (const SegmentAbstraction& s : a.segments) {
    segment_faces += static_cast<int>(
        std::count(l.segmentation.face_segment.begin(), l.segmentation.face_segment.end(), s.segment));
  }
  EXPECT_EQ(static_cast<int>(support.size()), segment_faces);
}

}  // namespace

TEST(WrapRegionsAbstractor, a_box_gives_six_planes_named_by_their_axes) {
  Labelled l = single("box", {box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.2, 0.1, 0.3))}, "body");
  const Abstraction a = make_abstractor()->abstract(l.shape, l.segmentation, l.names, context());
  ASSERT_EQ(a.segments.size(), 1u);
  expect_valid(a, l);
  const SegmentAbstraction& s = a.segments[0];
  EXPECT_EQ(count_family(s, SurfaceFamily::Plane), 6);
  std::set<std::string> names;
  for (const Surface& surface : s.surfaces) names.insert(surface.name);
  for (const char* tag : {"+x", "-x", "+y", "-y", "+z", "-z"}) {
    EXPECT_EQ(names.count(std::string("body:") + tag), 1u) << tag;
  }
  for (const Surface& surface : s.surfaces) {
    if (surface.name != "body:+z") continue;
    EXPECT_NEAR(surface.parameters[2], 1.0, 0.02);
    EXPECT_NEAR(surface.parameters[3], 0.3, 0.02);  // the offset puts it slightly outside
  }
}

TEST(WrapRegionsAbstractor, two_interpenetrating_boxes_give_one_closed_volume) {
  // Each box is closed, but together they are a self-intersecting soup, not a manifold.
  Labelled l = single("cross",
                      {box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.3, 0.08, 0.08)),
                       box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.08, 0.3, 0.08))},
                      "cross");
  const Mesh& in = l.shape.mesh;
  ASSERT_EQ(in.V.rows() - 3 * in.F.rows() / 2 + in.F.rows(), 4);  // two components, each a sphere
  const Abstraction a = make_abstractor()->abstract(l.shape, l.segmentation, l.names, context());
  ASSERT_EQ(a.segments.size(), 1u);
  expect_valid(a, l);
  // One connected component: every face reachable from face 0 (Euler: closed genus-0 surface).
  const Mesh& v = a.segments[0].volume;
  EXPECT_EQ(v.V.rows() - 3 * v.F.rows() / 2 + v.F.rows(), 2);
  EXPECT_GE(count_family(a.segments[0], SurfaceFamily::Plane), 6);
}

TEST(WrapRegionsAbstractor, a_ball_gives_one_spherical_or_free_form_region) {
  Sphere ball;
  ball.radius = 0.3;
  Labelled l = single("ball", {sphere_mesh(ball, 3).mesh}, "ball");
  const Abstraction a = make_abstractor()->abstract(l.shape, l.segmentation, l.names, context());
  ASSERT_EQ(a.segments.size(), 1u);
  expect_valid(a, l);
  const SegmentAbstraction& s = a.segments[0];
  EXPECT_EQ(count_family(s, SurfaceFamily::Plane), 0);
  double curved = 0.0, total = 0.0;
  for (const Surface& surface : s.surfaces) {
    total += surface.area;
    if (surface.family == SurfaceFamily::Sphere) {
      EXPECT_NEAR(surface.parameters[3], 0.3, 0.03);
      EXPECT_EQ(surface.name.rfind("ball:radial", 0), 0u);
    }
    if (surface.family == SurfaceFamily::Sphere || surface.family == SurfaceFamily::FreeForm) curved += surface.area;
  }
  EXPECT_NEAR(curved / total, 1.0, 1e-9);
}

TEST(WrapRegionsAbstractor, generated_car_bodies_are_closed_with_several_planes) {
  GenerateOptions g;
  g.count = 2;
  g.seed = 21;
  g.threads = 1;
  Collection cars = generate_collection(g);
  std::shared_ptr<Abstractor> abstractor = make_abstractor({{"samples", 500}, {"surface_samples", 32}});
  for (const Shape& shape : cars.shapes) {
    Labelled car = segment_by_labels(shape);
    const Abstraction a = abstractor->abstract(car.shape, car.segmentation, car.names, context());
    expect_valid(a, car);
    bool body = false;
    for (const SegmentAbstraction& s : a.segments) {
      if (car.names[static_cast<std::size_t>(s.segment)] != "body") continue;
      body = true;
      EXPECT_GE(count_family(s, SurfaceFamily::Plane), 4) << shape.id;
    }
    EXPECT_TRUE(body) << shape.id;
  }
}

TEST(WrapRegionsAbstractor, same_seed_same_result_whatever_the_threads) {
  Labelled box_shape = single("box", {box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.2, 0.1, 0.3))}, "body");
  Sphere ball;
  ball.radius = 0.3;
  Labelled ball_shape = single("ball", {sphere_mesh(ball, 2).mesh}, "ball");
  std::vector<const Labelled*> shapes = {&box_shape, &ball_shape, &box_shape};
  std::shared_ptr<Abstractor> abstractor = make_abstractor({{"samples", 300}, {"surface_samples", 32}});
  auto run = [&](int threads, unsigned long long seed) {
    std::vector<nlohmann::json> out(shapes.size());
    parallel_for(shapes.size(), threads, [&](std::size_t i) {
      out[i] = abstractor->abstract(shapes[i]->shape, shapes[i]->segmentation, shapes[i]->names, context(seed));
    });
    return nlohmann::json(out).dump();
  };
  const std::string one = run(1, 9);
  EXPECT_EQ(one, run(2, 9));
  EXPECT_NE(one, run(2, 10));
}

TEST(WrapRegionsAbstractor, options_out_of_range_fail_construction) {
  EXPECT_THROW(make_abstractor({{"alpha", 0.0}}), PluginError);
  EXPECT_THROW(make_abstractor({{"max_angle_deg", 120.0}}), PluginError);
  EXPECT_THROW(make_abstractor({{"min_region_size", 0.9}}), PluginError);
  EXPECT_NO_THROW(make_abstractor({{"alpha", 0.1}, {"offset", 0.01}}));
}

TEST(WrapRegionsAbstractor, a_segment_without_area_is_an_input_error) {
  Shape shape;
  shape.id = "flat";
  shape.source = "generated:test";
  shape.mesh.V = MatrixX3d::Zero(3, 3);
  shape.mesh.F.resize(1, 3);
  shape.mesh.F << 0, 1, 2;
  shape.mesh.labels = {"sliver"};
  Labelled l = segment_by_labels(std::move(shape));
  try {
    make_abstractor()->abstract(l.shape, l.segmentation, l.names, context());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sliver"), std::string::npos) << e.what();
  }
}
