#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <utility>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"

using namespace cohandle;

namespace {

// Closed and consistently oriented: every directed edge of a part occurs exactly once and its
// reverse exactly once, within that part.
void expect_parts_closed_and_outward(const Mesh& mesh, const std::string& what) {
  std::map<std::string, std::map<std::pair<int, int>, int>> edges;
  std::map<std::string, double> volume;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const std::string& part = mesh.labels[f];
    for (int k = 0; k < 3; ++k) edges[part][{mesh.F(f, k), mesh.F(f, (k + 1) % 3)}] += 1;
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    volume[part] += a.dot(b.cross(c)) / 6.0;
  }
  for (const auto& [part, directed] : edges) {
    int bad = 0;
    for (const auto& [edge, n] : directed) {
      auto reverse = directed.find({edge.second, edge.first});
      if (n != 1 || reverse == directed.end() || reverse->second != 1) ++bad;
    }
    EXPECT_EQ(bad, 0) << what << " part " << part << " has open or inconsistent edges";
    EXPECT_GT(volume[part], 0.0) << what << " part " << part << " is not oriented outward";
  }
}

}  // namespace

TEST(BuildModel, every_family_builds_finite_closed_labelled_meshes) {
  for (const std::string& family : family_names()) {
    const std::size_t surfaces = [&] {
      GenerateOptions o;
      o.family = family;
      o.count = 1;
      return generate_collection(o).truth->surface_names.size();
    }();
    for (std::size_t index = 0; index < 6; ++index) {
      const auto parameters = sample_parameters(family, 11, index);
      // The coarsest tessellation, the default, and one with odd counts everywhere.
      const double density = index < 2 ? 0.01 : index < 4 ? 1.0 : 2.7;
      std::vector<int> face_surface;
      const Mesh mesh = build_model(family, parameters, density, &face_surface);
      const std::string what = family + " #" + std::to_string(index) + " density " + std::to_string(density);
      ASSERT_GT(mesh.F.rows(), 0) << what;
      ASSERT_EQ(face_surface.size(), static_cast<std::size_t>(mesh.F.rows())) << what;
      ASSERT_EQ(mesh.labels.size(), static_cast<std::size_t>(mesh.F.rows())) << what;
      EXPECT_TRUE(mesh.V.allFinite()) << what;
      EXPECT_GE(mesh.F.minCoeff(), 0);
      EXPECT_LT(mesh.F.maxCoeff(), mesh.V.rows());
      const double diagonal = (mesh.V.colwise().maxCoeff() - mesh.V.colwise().minCoeff()).norm();
      int degenerate = 0, bad_id = 0;
      for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
        const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
        if ((b - a).cross(c - a).norm() <= 1e-12 * diagonal * diagonal) ++degenerate;
        if (face_surface[f] < 0 || static_cast<std::size_t>(face_surface[f]) >= surfaces) ++bad_id;
      }
      EXPECT_EQ(degenerate, 0) << what;
      EXPECT_EQ(bad_id, 0) << what;
      expect_parts_closed_and_outward(mesh, what);
    }
  }
}

TEST(BuildModel, face_surfaces_belong_to_the_face_part) {
  for (const std::string& family : family_names()) {
    GenerateOptions o;
    o.family = family;
    o.count = 3;
    const Collection c = generate_collection(o);
    const auto& names = c.truth->surface_names;
    for (std::size_t s = 0; s < c.shapes.size(); ++s) {
      const Mesh& mesh = c.shapes[s].mesh;
      int mismatched = 0;
      for (std::size_t f = 0; f < mesh.labels.size(); ++f) {
        if (names[c.truth->models[s].face_surface[f]].rfind(mesh.labels[f] + ":", 0) != 0) ++mismatched;
      }
      EXPECT_EQ(mismatched, 0) << family;
    }
  }
}

TEST(BuildModel, density_scales_the_vertex_count) {
  for (const std::string& family : family_names()) {
    const auto parameters = sample_parameters(family, 3, 0);
    const Mesh coarse = build_model(family, parameters, 1.0, nullptr);
    const Mesh fine = build_model(family, parameters, 10.0, nullptr);
    EXPECT_GE(coarse.V.rows(), 1000) << family;
    EXPECT_LE(coarse.V.rows(), 5000) << family;
    EXPECT_GT(fine.V.rows(), 5 * coarse.V.rows()) << family;
  }
}

TEST(BuildModel, wheel_geometry_follows_the_parameters) {
  auto parameters = sample_parameters("cars", 5, 0);
  parameters["wheel_radius"] = 0.37;
  std::vector<int> face_surface;
  const Mesh mesh = build_model("cars", parameters, 1.0, &face_surface);
  GenerateOptions o;
  const auto names = generate_collection(o).truth->surface_names;
  const int tread = static_cast<int>(std::find(names.begin(), names.end(), "wheel-front-left:tread") - names.begin());
  // The front wheels' axle is at height r (standing on the ground) and z = wheelbase / 2.
  const double r = 0.37, z_axle = parameters.at("wheelbase") / 2;
  int counted = 0, off = 0;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (face_surface[f] != tread) continue;
    for (int k = 0; k < 3; ++k) {
      const double dy = mesh.V(mesh.F(f, k), 1) - r, dz = mesh.V(mesh.F(f, k), 2) - z_axle;
      ++counted;
      if (std::abs(std::hypot(dy, dz) - r) > 1e-9) ++off;
    }
  }
  EXPECT_GT(counted, 0);
  EXPECT_EQ(off, 0);
}

TEST(BuildModel, missing_or_invalid_parameters_throw) {
  auto parameters = sample_parameters("airplanes", 1, 0);
  parameters.erase("wing_span");
  try {
    build_model("airplanes", parameters, 1.0, nullptr);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wing_span"), std::string::npos) << e.what();
  }
  auto negative = sample_parameters("cars", 1, 0);
  negative["wheel_radius"] = -0.1;
  EXPECT_THROW(build_model("cars", negative, 1.0, nullptr), InputError);
  EXPECT_THROW(build_model("cars", sample_parameters("cars", 1, 0), 0.0, nullptr), InputError);
  EXPECT_THROW(build_model("boats", {}, 1.0, nullptr), InputError);
}

TEST(BuildModel, edited_parameters_still_give_closed_meshes) {
  for (const std::string& family : family_names()) {
    const auto original = sample_parameters(family, 21, 0);
    for (const FamilyParameter& p : family_info(family).parameters) {
      if (p.unit == "flag" || p.unit == "count") continue;
      for (double factor : {0.8, 1.2}) {
        const auto edited = rebuild_parameters(family, original, {{p.name, factor * original.at(p.name)}});
        const Mesh mesh = build_model(family, edited, 0.5, nullptr);
        const std::string what = family + " " + p.name + " x" + std::to_string(factor);
        EXPECT_TRUE(mesh.V.allFinite()) << what;
        expect_parts_closed_and_outward(mesh, what);
      }
    }
  }
}

namespace {

// Area-weighted mean outward normal of the faces with surface `name`.
Eigen::Vector3d mean_normal(const Mesh& mesh, const std::vector<int>& face_surface,
                            const std::vector<std::string>& names, const std::string& name) {
  const int id = static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    if (face_surface[f] != id) continue;
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)), b = mesh.V.row(mesh.F(f, 1)), c = mesh.V.row(mesh.F(f, 2));
    sum += (b - a).cross(c - a);
  }
  return sum.normalized();
}

}  // namespace

TEST(BuildModel, surface_ids_match_the_geometry) {
  struct Expectation {
    std::string family, surface;
    Eigen::Vector3d direction;
  };
  const std::vector<Expectation> expectations = {
      {"cars", "body:roof", {0, 1, 0}},
      {"cars", "body:underside", {0, -1, 0}},
      {"cars", "body:front", {0, 0, 1}},
      {"cars", "body:left", {1, 0, 0}},
      {"cars", "wheel-front-left:outer-cap", {1, 0, 0}},
      {"cars", "wheel-back-right:outer-cap", {-1, 0, 0}},
      {"cars", "wheel-back-right:inner-cap", {1, 0, 0}},
      {"cars", "spoiler:wing-upper", {0, 1, 0}},
      {"airplanes", "wing-left:upper", {0, 1, 0}},
      {"airplanes", "wing-right:tip", {-1, 0, 0}},
      {"airplanes", "fuselage:nose", {0, 0, 1}},
      {"airplanes", "fin:left", {1, 0, 0}},
      {"scooters", "seat:top", {0, 1, 0}},
      {"scooters", "head:lamp", {0, 0, 1}},
      {"scooters", "wheel-front:left-cap", {1, 0, 0}},
      {"bicycles", "saddle:top", {0, 1, 0}},
      {"bicycles", "bottle:cap", {0, 0.95, 0.31}},
  };
  for (const Expectation& e : expectations) {
    GenerateOptions o;
    o.family = e.family;
    o.count = 1;
    const auto names = generate_collection(o).truth->surface_names;
    auto parameters = sample_parameters(e.family, 2, 0);
    for (const char* flag : {"has_spoiler", "has_bottle"}) {
      if (parameters.count(flag)) parameters[flag] = 1.0;
    }
    std::vector<int> face_surface;
    const Mesh mesh = build_model(e.family, parameters, 1.0, &face_surface);
    EXPECT_GT(mean_normal(mesh, face_surface, names, e.surface).dot(e.direction.normalized()), 0.7)
        << e.family << " " << e.surface;
  }
}
