#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>
#include <set>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/generate/generator.h"
#include "cohandle/geometry/check_closed_volume.h"
#include "cohandle/geometry/primitive_mesh.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/abstractor.h"
#include "support/plugin_stages.h"
#include "support/build_paths.h"

using namespace cohandle;

namespace {

PluginHost& host() { return test::build_plugin_host("libcohandle-primitive-fit.so"); }

std::shared_ptr<Abstractor> make_abstractor(const nlohmann::json& params = nlohmann::json::object()) {
  return test::make_stage<Abstractor>(host(), StageKind::Abstract, "primitive-fit", params);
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

// Appends `part` labelled `label` to `mesh`.
void append(Mesh& mesh, const Mesh& part, const std::string& label) {
  const Eigen::Index v0 = mesh.V.rows();
  const Eigen::Index f0 = mesh.F.rows();
  mesh.V.conservativeResize(v0 + part.V.rows(), 3);
  mesh.V.bottomRows(part.V.rows()) = part.V;
  mesh.F.conservativeResize(f0 + part.F.rows(), 3);
  mesh.F.bottomRows(part.F.rows()) = (part.F.array() + static_cast<int>(v0)).matrix();
  mesh.labels.insert(mesh.labels.end(), static_cast<std::size_t>(part.F.rows()), label);
}

// A toy car: a box body, a wheel (cylinder along x) and a ball.
Labelled toy_shape() {
  Shape shape;
  shape.id = "toy";
  shape.source = "generated:test";
  OrientedBox body;
  body.center = Eigen::Vector3d(0, 0.1, 0);
  body.half_extents = Eigen::Vector3d(0.15, 0.1, 0.35);
  append(shape.mesh, box_mesh(body).mesh, "body");
  Cylinder wheel;
  wheel.center = Eigen::Vector3d(0.2, -0.05, 0.25);
  wheel.axis = Eigen::Vector3d::UnitX();
  wheel.radius = 0.08;
  wheel.length = 0.05;
  append(shape.mesh, cylinder_mesh(wheel, 48).mesh, "wheel-front-left");
  Sphere ball;
  ball.center = Eigen::Vector3d(0, 0.3, -0.2);
  ball.radius = 0.05;
  append(shape.mesh, sphere_mesh(ball, 3).mesh, "ball");
  return segment_by_labels(std::move(shape));
}

const Surface* find_surface(const SegmentAbstraction& s, const std::string& name) {
  for (const Surface& surface : s.surfaces) {
    if (surface.name == name) return &surface;
  }
  return nullptr;
}

const SegmentAbstraction& segment_named(const Abstraction& a, const Labelled& l, const std::string& name) {
  for (const SegmentAbstraction& s : a.segments) {
    if (l.names[static_cast<std::size_t>(s.segment)] == name) return s;
  }
  throw std::runtime_error("no segment " + name);
}

std::set<std::string> surface_names(const SegmentAbstraction& s) {
  std::set<std::string> names;
  for (const Surface& surface : s.surfaces) names.insert(surface.name);
  return names;
}

// The contract every abstraction must meet, whatever its primitive.
void expect_valid(const Abstraction& a, const Labelled& l, double coverage) {
  EXPECT_EQ(a.shape_id, l.shape.id);
  int previous = -1;
  std::set<int> support;
  for (const SegmentAbstraction& s : a.segments) {
    EXPECT_GT(s.segment, previous);
    previous = s.segment;
    VolumeCheck check = check_closed_volume(s.volume);
    EXPECT_TRUE(check.ok) << l.names[static_cast<std::size_t>(s.segment)] << ": " << check.problem;
    EXPECT_GE(s.coverage, coverage);
    std::vector<int> covered;
    std::set<std::string> names;
    for (const Surface& surface : s.surfaces) {
      EXPECT_TRUE(names.insert(surface.name).second) << "repeated name " << surface.name;
      // "<segment>:<tag>", or "<segment>#<k>:<tag>" for the k-th piece of a split segment.
      const std::string& segment_name = l.names[static_cast<std::size_t>(s.segment)];
      EXPECT_TRUE(surface.name.rfind(segment_name + ":", 0) == 0 || surface.name.rfind(segment_name + "#", 0) == 0)
          << surface.name;
      EXPECT_EQ(surface.segment, s.segment);
      EXPECT_GT(surface.area, 0.0);
      EXPECT_GE(surface.samples.rows(), 16);
      EXPECT_NEAR(surface.pca_frame.determinant(), 1.0, 1e-9);
      EXPECT_FALSE(surface.primitive.empty());
      covered.insert(covered.end(), surface.faces.begin(), surface.faces.end());
      for (int f : surface.support_faces) {
        EXPECT_EQ(l.segmentation.face_segment[static_cast<std::size_t>(f)], s.segment);
        EXPECT_TRUE(support.insert(f).second);
      }
      if (surface.family == SurfaceFamily::Plane) {
        ASSERT_EQ(surface.parameters.size(), 4u);
        Eigen::Vector3d n(surface.parameters[0], surface.parameters[1], surface.parameters[2]);
        EXPECT_NEAR((n - surface.normal).norm(), 0.0, 1e-9);
        EXPECT_NEAR(n.dot(surface.centroid), surface.parameters[3], 1e-9);
      }
    }
    std::sort(covered.begin(), covered.end());
    ASSERT_EQ(covered.size(), static_cast<std::size_t>(s.volume.F.rows()));
    for (std::size_t i = 0; i < covered.size(); ++i) EXPECT_EQ(covered[i], static_cast<int>(i));
  }
  EXPECT_EQ(support.size(), l.segmentation.face_segment.size()) << "support faces must partition the shape's faces";
}

StageContext context(unsigned long long seed = 1) {
  StageContext c;
  c.seed = seed;
  return c;
}

}  // namespace

TEST(PrimitiveFitAbstractor, fits_boxes_cylinders_and_spheres_with_stable_names) {
  Labelled toy = toy_shape();
  Abstraction a = make_abstractor()->abstract(toy.shape, toy.segmentation, toy.names, context());
  ASSERT_EQ(a.segments.size(), 3u);
  expect_valid(a, toy, 0.9);

  const SegmentAbstraction& body = segment_named(a, toy, "body");
  EXPECT_EQ(surface_names(body),
            (std::set<std::string>{"body:+x", "body:-x", "body:+y", "body:-y", "body:+z", "body:-z"}));
  const Surface* top = find_surface(body, "body:+y");
  ASSERT_NE(top, nullptr);
  EXPECT_EQ(top->primitive, "box");
  EXPECT_EQ(top->family, SurfaceFamily::Plane);
  EXPECT_NEAR(top->parameters[3], 0.2, 0.005);  // n = +y, d = top height
  EXPECT_NEAR(top->area, 0.3 * 0.7, 0.3 * 0.7 * 0.04);
  EXPECT_NEAR(top->normal.y(), 1.0, 1e-9);

  const SegmentAbstraction& wheel = segment_named(a, toy, "wheel-front-left");
  EXPECT_EQ(surface_names(wheel), (std::set<std::string>{"wheel-front-left:+x", "wheel-front-left:-x",
                                                         "wheel-front-left:radial"}));
  const Surface* tread = find_surface(wheel, "wheel-front-left:radial");
  ASSERT_NE(tread, nullptr);
  EXPECT_EQ(tread->family, SurfaceFamily::Cylinder);
  EXPECT_EQ(tread->primitive, "cylinder");
  ASSERT_EQ(tread->parameters.size(), 8u);
  EXPECT_GT(std::abs(tread->parameters[3]), 0.999);  // axis along x
  EXPECT_NEAR(tread->parameters[6], 0.08, 0.08 * 0.03);
  EXPECT_NEAR(tread->parameters[7], 0.05, 0.05 * 0.05);
  EXPECT_LT(tread->normal.norm(), 0.05);  // a closed radial surface has no mean direction
  EXPECT_FALSE(tread->support_faces.empty());

  const SegmentAbstraction& ball = segment_named(a, toy, "ball");
  ASSERT_EQ(ball.surfaces.size(), 1u);
  EXPECT_EQ(ball.surfaces[0].name, "ball:radial");
  EXPECT_EQ(ball.surfaces[0].family, SurfaceFamily::Sphere);
  EXPECT_NEAR(ball.surfaces[0].parameters[3], 0.05, 0.05 * 0.02);
}

TEST(PrimitiveFitAbstractor, honours_the_coverage_and_primitive_options) {
  Labelled toy = toy_shape();
  Abstraction a = make_abstractor({{"coverage", 0.97}, {"primitives", {"box"}}, {"cylinder_segments", 12}})
                      ->abstract(toy.shape, toy.segmentation, toy.names, context());
  expect_valid(a, toy, 0.97);
  for (const SegmentAbstraction& s : a.segments) {
    for (const Surface& surface : s.surfaces) EXPECT_EQ(surface.primitive, "box");
  }
  Abstraction c = make_abstractor({{"cylinder_segments", 12}})->abstract(toy.shape, toy.segmentation, toy.names, context());
  EXPECT_EQ(segment_named(c, toy, "wheel-front-left").volume.F.rows(), 4 * 12);
  try {
    make_abstractor({{"primitives", {"box", "cone"}}});
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_NE(std::string(e.what()).find("'cone'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(make_abstractor({{"primitives", nlohmann::json::array()}}), PluginError);
}

TEST(PrimitiveFitAbstractor, same_seed_same_result_whatever_the_threads) {
  GenerateOptions g;
  g.count = 3;
  g.seed = 4;
  g.threads = 1;
  Collection cars = generate_collection(g);
  std::vector<Labelled> shapes;
  for (const Shape& s : cars.shapes) shapes.push_back(segment_by_labels(s));
  std::shared_ptr<Abstractor> abstractor = make_abstractor({{"samples", 500}, {"surface_samples", 32}});
  auto run = [&](int threads, unsigned long long seed) {
    std::vector<nlohmann::json> out(shapes.size());
    parallel_for(shapes.size(), threads, [&](std::size_t i) {
      out[i] = abstractor->abstract(shapes[i].shape, shapes[i].segmentation, shapes[i].names, context(seed));
    });
    return nlohmann::json(out).dump();
  };
  const std::string one = run(1, 9);
  EXPECT_EQ(one, run(2, 9));
  EXPECT_EQ(one, run(3, 9));
  EXPECT_NE(one, run(2, 10));
}

TEST(PrimitiveFitAbstractor, generated_cars_get_cylinder_wheels_across_and_a_box_body) {
  GenerateOptions g;
  g.count = 4;
  g.seed = 21;
  g.threads = 1;
  Collection cars = generate_collection(g);
  std::shared_ptr<Abstractor> abstractor = make_abstractor();
  for (const Shape& shape : cars.shapes) {
    Labelled car = segment_by_labels(shape);
    Abstraction a = abstractor->abstract(car.shape, car.segmentation, car.names, context());
    expect_valid(a, car, 0.9);
    for (const SegmentAbstraction& s : a.segments) {
      const std::string& name = car.names[static_cast<std::size_t>(s.segment)];
      if (name.rfind("wheel-", 0) == 0) {
        const Surface* radial = find_surface(s, name + ":radial");
        ASSERT_NE(radial, nullptr) << shape.id << " " << name;
        EXPECT_EQ(radial->family, SurfaceFamily::Cylinder);
        // x is the car's width axis (generator.md).
        EXPECT_GT(std::abs(radial->parameters[3]), 0.99) << shape.id << " " << name;
        EXPECT_NE(find_surface(s, name + ":+x"), nullptr);
        EXPECT_NE(find_surface(s, name + ":-x"), nullptr);
      }
      if (name == "body") {
        EXPECT_EQ(s.surfaces.size(), 6u) << shape.id;
        EXPECT_EQ(s.surfaces[0].primitive, "box") << shape.id;
        EXPECT_NE(find_surface(s, "body:+y"), nullptr);
      }
    }
  }
}

// A body of two closed meshes (a lower body and a smaller cabin on it, sunk into it) and a
// small separate knob on the cabin's roof, under one label.
Labelled two_piece_body() {
  Shape shape;
  shape.id = "two-piece";
  shape.source = "generated:test";
  OrientedBox lower;
  lower.center = Eigen::Vector3d(0, 0.1, 0);
  lower.half_extents = Eigen::Vector3d(0.15, 0.08, 0.4);
  append(shape.mesh, box_mesh(lower).mesh, "body");
  OrientedBox cabin;
  cabin.center = Eigen::Vector3d(0, 0.22, -0.05);
  cabin.half_extents = Eigen::Vector3d(0.12, 0.06, 0.2);
  append(shape.mesh, box_mesh(cabin).mesh, "body");
  OrientedBox knob;
  knob.center = Eigen::Vector3d(0, 0.29, -0.05);
  knob.half_extents = Eigen::Vector3d(0.01, 0.01, 0.01);
  append(shape.mesh, box_mesh(knob).mesh, "body");
  return segment_by_labels(std::move(shape));
}

TEST(PrimitiveFitAbstractor, split_components_gives_each_piece_of_a_segment_its_primitive) {
  Labelled body = two_piece_body();
  // Without the option the segment is one box around both pieces.
  Abstraction whole = make_abstractor()->abstract(body.shape, body.segmentation, body.names, context());
  ASSERT_EQ(whole.segments.size(), 1u);
  EXPECT_EQ(whole.segments[0].surfaces.size(), 6u);

  Abstraction a = make_abstractor({{"split_components", true}})->abstract(body.shape, body.segmentation, body.names, context());
  expect_valid(a, body, 0.9);
  ASSERT_EQ(a.segments.size(), 1u);
  const SegmentAbstraction& s = a.segments[0];
  ASSERT_EQ(s.surfaces.size(), 12u);
  EXPECT_EQ(s.volume.F.rows(), 24);  // two boxes, one volume of two closed pieces
  const Surface* top = find_surface(s, "body:+y");
  const Surface* roof = find_surface(s, "body#2:+y");
  ASSERT_NE(top, nullptr);
  ASSERT_NE(roof, nullptr);
  EXPECT_NEAR(top->parameters[3], 0.18, 0.005);   // the lower body's top
  EXPECT_NEAR(roof->parameters[3], 0.28, 0.006);  // the cabin's roof (the knob stays outside the 90 %)
  const Surface* cabin_side = find_surface(s, "body#2:+x");
  ASSERT_NE(cabin_side, nullptr);
  EXPECT_NEAR(cabin_side->parameters[3], 0.12, 0.005);
  // Support faces: the lower body's faces support its box only, the cabin's and the knob's
  // (joined to the nearest piece, the cabin) the cabin's box only.
  for (const Surface& surface : s.surfaces) {
    const bool cabin = surface.name.rfind("body#2:", 0) == 0;
    for (int f : surface.support_faces) EXPECT_EQ(f >= 12, cabin) << surface.name << " face " << f;
  }
  // The same call gives the same result; a pieceless segment is abstracted as without the option.
  EXPECT_EQ(nlohmann::json(a).dump(),
            nlohmann::json(make_abstractor({{"split_components", true}})
                               ->abstract(body.shape, body.segmentation, body.names, context()))
                .dump());
  Labelled toy = toy_shape();
  EXPECT_EQ(nlohmann::json(make_abstractor()->abstract(toy.shape, toy.segmentation, toy.names, context())).dump(),
            nlohmann::json(make_abstractor({{"split_components", true}})
                               ->abstract(toy.shape, toy.segmentation, toy.names, context()))
                .dump());
  EXPECT_THROW(make_abstractor({{"min_component_share", 0.7}}), PluginError);
}

TEST(PrimitiveFitAbstractor, split_components_gives_generated_cars_a_cabin_box) {
  GenerateOptions g;
  g.count = 3;
  g.seed = 21;
  g.threads = 1;
  Collection cars = generate_collection(g);
  std::shared_ptr<Abstractor> abstractor = make_abstractor({{"split_components", true}});
  for (const Shape& shape : cars.shapes) {
    Labelled car = segment_by_labels(shape);
    Abstraction a = abstractor->abstract(car.shape, car.segmentation, car.names, context());
    expect_valid(a, car, 0.9);
    const SegmentAbstraction& body = segment_named(a, car, "body");
    ASSERT_EQ(body.surfaces.size(), 12u) << shape.id;
    const Surface* deck = find_surface(body, "body:+y");
    const Surface* roof = find_surface(body, "body#2:+y");
    const Surface* front = find_surface(body, "body:+z");
    const Surface* windshield = find_surface(body, "body#2:+z");
    ASSERT_TRUE(deck && roof && front && windshield) << shape.id;
    EXPECT_GT(roof->parameters[3], deck->parameters[3] + 0.02) << shape.id;          // the cabin sits on top
    EXPECT_LT(windshield->parameters[3], front->parameters[3] - 0.05) << shape.id;   // and is shorter
    // Wheels stay one cylinder each.
    EXPECT_EQ(segment_named(a, car, "wheel-front-left").surfaces.size(), 3u) << shape.id;
  }
}

TEST(PrimitiveFitAbstractor, kenney_car_wheels_are_cylinders) {
  std::shared_ptr<Abstractor> abstractor = make_abstractor();
  for (const char* model : {"sedan", "race", "suv", "police", "tractor", "truck-flat"}) {
    Shape shape;
    shape.id = model;
    shape.source = std::string(COHANDLE_SHARED_DATA_DIR) + "/kenney-cars/" + model + ".obj";
    shape.mesh = read_mesh(shape.source);
    shape.frame = normalize(shape.mesh);
    Labelled car = segment_by_labels(shape);
    Abstraction a = abstractor->abstract(car.shape, car.segmentation, car.names, context());
    expect_valid(a, car, 0.9);
    int wheels = 0;
    for (const SegmentAbstraction& s : a.segments) {
      const std::string& name = car.names[static_cast<std::size_t>(s.segment)];
      if (name.rfind("wheel-", 0) != 0) continue;
      const Surface* radial = find_surface(s, name + ":radial");
      ASSERT_NE(radial, nullptr) << model << " " << name;
      // Road wheels turn about the width axis x; the suv's spare wheel ("wheel-back") hangs on
      // its tailgate, facing backwards.
      const bool road_wheel = name.find("-left") != std::string::npos || name.find("-right") != std::string::npos;
      if (!road_wheel) continue;
      ++wheels;
      EXPECT_GT(std::abs(radial->parameters[3]), 0.99) << model << " " << name;
    }
    EXPECT_EQ(wheels, 4) << model;
  }
}

TEST(PrimitiveFitAbstractor, degenerate_segments_are_input_errors_naming_shape_and_segment) {
  Labelled toy = toy_shape();
  // A segment of one zero-area triangle.
  Shape flat = toy.shape;
  flat.mesh.V.conservativeResize(flat.mesh.V.rows() + 3, 3);
  const int v = static_cast<int>(flat.mesh.V.rows()) - 3;
  flat.mesh.V.bottomRows(3) << 0, 0, 0, 1, 1, 1, 2, 2, 2;
  flat.mesh.F.conservativeResize(flat.mesh.F.rows() + 1, 3);
  flat.mesh.F.bottomRows(1) << v, v + 1, v + 2;
  flat.mesh.labels.push_back("antenna");
  Labelled bad = segment_by_labels(flat);
  std::shared_ptr<Abstractor> abstractor = make_abstractor();
  try {
    abstractor->abstract(bad.shape, bad.segmentation, bad.names, context());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("'toy'"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("'antenna'"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("no area"), std::string::npos) << e.what();
  }
  // A sliver: positive area, but its samples lie on a line.
  flat.mesh.V.bottomRows(3) << 0, 0, 0, 1, 0, 0, 0.5, 1e-9, 0;
  bad = segment_by_labels(flat);
  try {
    abstractor->abstract(bad.shape, bad.segmentation, bad.names, context());
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(e.message().find("'antenna'"), std::string::npos) << e.what();
  }
  // A segmentation that does not match the mesh.
  Labelled mismatched = toy;
  mismatched.segmentation.face_segment.pop_back();
  EXPECT_THROW(abstractor->abstract(mismatched.shape, mismatched.segmentation, mismatched.names, context()),
               InputError);
}
