#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "cohandle/error.h"
#include "cohandle/generate/generator.h"

using namespace cohandle;
namespace fs = std::filesystem;

namespace {

class TempFolder {
 public:
  TempFolder() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() /
            ("cohandle-generate-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempFolder() { fs::remove_all(path_); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> labels_of(const Shape& shape) { return {shape.mesh.labels.begin(), shape.mesh.labels.end()}; }

GenerateOptions options(const std::string& family, int count, unsigned long long seed = 1) {
  GenerateOptions o;
  o.family = family;
  o.count = count;
  o.seed = seed;
  return o;
}

}  // namespace

TEST(GenerateCollection, shapes_are_named_normalised_and_carry_truth) {
  const Collection c = generate_collection(options("scooters", 3));
  EXPECT_EQ(c.category, "scooters");
  ASSERT_EQ(c.shapes.size(), 3u);
  ASSERT_TRUE(c.truth.has_value());
  EXPECT_EQ(c.truth->family, "scooters");
  EXPECT_EQ(c.truth->couplings.size(), family_info("scooters").couplings.size());
  for (std::size_t i = 0; i < 3; ++i) {
    const Shape& s = c.shapes[i];
    EXPECT_EQ(s.id, "scooter-0" + std::to_string(i));
    EXPECT_EQ(s.source, "generated:scooters");
    EXPECT_EQ(c.truth->models[i].id, s.id);
    EXPECT_EQ(c.truth->models[i].face_surface.size(), static_cast<std::size_t>(s.mesh.F.rows()));
    const Eigen::RowVector3d lo = s.mesh.V.colwise().minCoeff(), hi = s.mesh.V.colwise().maxCoeff();
    EXPECT_NEAR((hi - lo).norm(), 1.0, 1e-9);
    EXPECT_NEAR((hi + lo).norm(), 0.0, 1e-9);
  }
}

TEST(GenerateCollection, ids_get_more_digits_for_large_collections) {
  GenerateOptions o = options("cars", 101);
  o.density = 0.01;
  const Collection c = generate_collection(o);
  EXPECT_EQ(c.shapes.front().id, "car-000");
  EXPECT_EQ(c.shapes.back().id, "car-100");
}

TEST(GenerateCollection, optional_parts_vary_across_a_collection) {
  auto count_with = [](const Collection& c, const std::string& part) {
    return std::count_if(c.shapes.begin(), c.shapes.end(),
                         [&](const Shape& s) { return labels_of(s).count(part) > 0; });
  };
  const Collection cars = generate_collection(options("cars", 20));
  for (const char* part : {"spoiler", "roof-box"}) {
    EXPECT_GT(count_with(cars, part), 0) << part;
    EXPECT_LT(count_with(cars, part), 20) << part;
  }
  EXPECT_EQ(count_with(cars, "wheel-back-right"), 20);
  const Collection planes = generate_collection(options("airplanes", 20));
  std::set<long> engines;
  for (const Shape& s : planes.shapes) {
    const auto labels = labels_of(s);
    engines.insert(
        std::count_if(labels.begin(), labels.end(), [](const std::string& l) { return l.rfind("engine-", 0) == 0; }));
  }
  EXPECT_EQ(engines, (std::set<long>{0, 2, 4}));
  const Collection scooters = generate_collection(options("scooters", 20));
  EXPECT_GT(count_with(scooters, "kickstand"), 0);
  EXPECT_LT(count_with(scooters, "kickstand"), 20);
}

TEST(GenerateCollection, every_surface_of_the_table_occurs_in_twenty_models) {
  for (const std::string& family : family_names()) {
    const Collection c = generate_collection(options(family, 20));
    std::set<int> seen;
    for (const ModelTruth& m : c.truth->models) seen.insert(m.face_surface.begin(), m.face_surface.end());
    for (std::size_t id = 0; id < c.truth->surface_names.size(); ++id) {
      EXPECT_TRUE(seen.count(static_cast<int>(id))) << family << " never has " << c.truth->surface_names[id];
    }
  }
}

TEST(GenerateCollection, surface_table_is_the_same_for_every_seed) {
  EXPECT_EQ(generate_collection(options("bicycles", 1, 1)).truth->surface_names,
            generate_collection(options("bicycles", 1, 99)).truth->surface_names);
}

TEST(GenerateCollection, bad_options_throw) {
  EXPECT_THROW(generate_collection(options("cars", 0)), InputError);
  GenerateOptions dense = options("cars", 1);
  dense.density = -1;
  EXPECT_THROW(generate_collection(dense), InputError);
  try {
    generate_collection(options("boats", 2));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("boats"), std::string::npos);
    for (const std::string& family : family_names()) EXPECT_NE(message.find(family), std::string::npos) << message;
  }
  std::string why;
  EXPECT_FALSE(options("cars", 0).is_valid(&why));
  EXPECT_NE(why.find("count"), std::string::npos);
  EXPECT_TRUE(options("cars", 1).is_valid(&why));
}

TEST(WriteGeneratedCollection, same_seed_same_bytes_on_any_thread_count) {
  TempFolder tmp;
  for (int threads : {1, 2}) {
    GenerateOptions o = options("airplanes", 4, 7);
    o.threads = threads;
    write_generated_collection(generate_collection(o), tmp / ("t" + std::to_string(threads)));
  }
  for (const char* file : {"truth.json", "airplane-00.obj", "airplane-03.obj"}) {
    const std::string one = read_file(tmp / (std::string("t1/") + file));
    EXPECT_FALSE(one.empty()) << file;
    EXPECT_EQ(one, read_file(tmp / (std::string("t2/") + file))) << file;
  }
  write_generated_collection(generate_collection(options("airplanes", 4, 8)), tmp / "other");
  EXPECT_NE(read_file(tmp / "t1/truth.json"), read_file(tmp / "other/truth.json"));
}

TEST(WriteGeneratedCollection, writes_objs_in_family_units_and_ordered_truth) {
  TempFolder tmp;
  const Collection c = generate_collection(options("cars", 2, 3));
  write_generated_collection(c, tmp / "out");
  std::set<std::string> files;
  for (const auto& entry : fs::directory_iterator(tmp / "out")) files.insert(entry.path().filename().string());
  EXPECT_EQ(files, (std::set<std::string>{"car-00.obj", "car-01.obj", "truth.json"}));

  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(read_file(tmp / "out/truth.json"));
  std::vector<std::string> keys;
  for (const auto& item : j.items()) keys.push_back(item.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"family", "seed", "surface_names", "couplings", "models"}));
  EXPECT_EQ(j["models"][0].begin().key(), "id");
  EXPECT_EQ(j.get<nlohmann::json>().get<GroundTruth>().models[1].face_surface, c.truth->models[1].face_surface);

  // The OBJ is in metres: the body spans the car's length, and groups are the part labels.
  std::ifstream obj(tmp / "out/car-01.obj");
  std::string line;
  double z_lo = 1e9, z_hi = -1e9;
  long faces = 0;
  std::set<std::string> groups;
  while (std::getline(obj, line)) {
    std::istringstream in(line);
    std::string tag;
    in >> tag;
    if (tag == "v") {
      double x, y, z;
      in >> x >> y >> z;
      z_lo = std::min(z_lo, z);
      z_hi = std::max(z_hi, z);
    } else if (tag == "f") {
      ++faces;
    } else if (tag == "g") {
      std::string name;
      in >> name;
      groups.insert(name);
    }
  }
  EXPECT_NEAR(z_hi - z_lo, c.truth->models[1].parameters.at("length"), 1e-6);
  EXPECT_EQ(faces, c.shapes[1].mesh.F.rows());
  EXPECT_EQ(groups, labels_of(c.shapes[1]));
  EXPECT_TRUE(groups.count("wheel-front-left"));
}

TEST(WriteGeneratedCollection, refuses_a_non_empty_folder) {
  TempFolder tmp;
  fs::create_directories(tmp / "busy");
  std::ofstream(tmp / "busy/keep.txt") << "x";
  try {
    write_generated_collection(generate_collection(options("cars", 1)), tmp / "busy");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(tmp / "busy"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(tmp / "busy/car-00.obj"));
  fs::create_directories(tmp / "empty");
  EXPECT_NO_THROW(write_generated_collection(generate_collection(options("cars", 1)), tmp / "empty"));
  EXPECT_TRUE(fs::exists(tmp / "empty/car-00.obj"));
}
