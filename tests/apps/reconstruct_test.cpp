// Component reconstruction (HS19 §3): the nearest component of the collection by the
// descriptor of average normal and principal vectors, aligned onto the replaced one.
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "cohandle/segment/replace_component.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace cohandle;
using cohandle::test::read_file;
using cohandle::test::run_cohandle;
using cohandle::test::TempDir;
using cohandle::test::write_file;

namespace {

std::string pipeline(const std::string& tasks) {
  return "version: 1\n"
         "name: reconstruct-test\n"
         "collection: { generate: bicycles, count: 6, seed: 1 }\n"
         "stages:\n"
         "  segment: { plugin: given-labels }\n"
         "  abstract: { plugin: primitive-fit }\n"
         "  cluster: { plugin: constrained-mean-shift }\n"
         "  propagate: { plugin: lp }\n"
         "output: { segments: false }\n"
         "tasks:\n" + tasks;
}

// The bounding box of the faces labelled `label`.
std::pair<Eigen::Vector3d, Eigen::Vector3d> box(const Mesh& m, const std::string& label) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    if (m.labels[static_cast<std::size_t>(f)] != label) continue;
    for (int c = 0; c < 3; ++c) {
      lo = lo.cwiseMin(m.V.row(m.F(f, c)).transpose());
      hi = hi.cwiseMax(m.V.row(m.F(f, c)).transpose());
    }
  }
  return {lo, hi};
}

// Three triangles of a corner with unequal edges (distinct principal values), one tilted by `tilt`.
Mesh triangles(double scale, double tilt) {
  Mesh m;
  m.V.resize(4, 3);
  m.V << 0, 0, 0, 1.5 * scale, 0, 0, 0, scale, tilt, 0, 0, 0.5 * scale;
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 0, 2, 3, 0, 3, 1;
  return m;
}

}  // namespace

TEST(Reconstruct, the_descriptor_is_invariant_to_translation_and_tells_shapes_apart) {
  const Mesh a = triangles(0.2, 0.0);
  Mesh moved = a;
  moved.V.rowwise() += Eigen::RowVector3d(0.3, -0.1, 0.2);
  const std::vector<int> faces = {0, 1, 2};
  EXPECT_NEAR(component_distance(component_descriptor(a, faces), component_descriptor(moved, faces)), 0.0, 1e-9);
  EXPECT_GT(component_distance(component_descriptor(a, faces), component_descriptor(triangles(0.2, 0.15), faces)), 1e-3);
  Mesh flat = a;
  flat.V.setZero();
  EXPECT_THROW(component_descriptor(flat, faces), InputError);
}

TEST(Reconstruct, a_component_is_replaced_by_the_nearest_and_aligned) {
  TempDir dir;
  write_file(dir / "p.yaml", pipeline("  - reconstruct: { shape: bicycle-02, segment: saddle }\n"));
  auto r = run_cohandle("run --quiet --threads 2 --out out p.yaml", dir.path().string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const fs::path folder = dir.path() / "out" / "edits" / "0-bicycle-02";
  const nlohmann::json summary = nlohmann::json::parse(read_file((folder / "reconstruct.json").string()));
  EXPECT_EQ(summary["segment"], "saddle");
  ASSERT_EQ(summary["candidates"].size(), 5u);
  EXPECT_EQ(summary["donor"], summary["candidates"][0]["shape"]);
  EXPECT_NE(summary["donor"], "bicycle-02");
  for (std::size_t k = 1; k < summary["candidates"].size(); ++k) {
    EXPECT_LE(summary["candidates"][k - 1]["distance"].get<double>(), summary["candidates"][k]["distance"].get<double>());
  }
  const Mesh rebuilt = read_mesh((folder / "reconstructed.obj").string());
  const Mesh original = read_mesh((folder / "original.obj").string());
  EXPECT_TRUE(fs::exists(folder / "reconstructed.glb"));
  // The other parts are as they were; the new saddle sits in the old one's box, one scale.
  const auto [lo, hi] = box(original, "saddle");
  const auto [new_lo, new_hi] = box(rebuilt, "saddle");
  EXPECT_NEAR((hi - lo).norm(), (new_hi - new_lo).norm(), 1e-5);
  EXPECT_LT(((lo + hi) - (new_lo + new_hi)).norm(), 1e-5);
  const auto [frame_lo, frame_hi] = box(original, "frame");
  const auto [new_frame_lo, new_frame_hi] = box(rebuilt, "frame");
  EXPECT_LT((frame_lo - new_frame_lo).norm() + (frame_hi - new_frame_hi).norm(), 1e-6);
  EXPECT_EQ(nlohmann::json::parse(read_file((dir.path() / "out" / "results.json").string()))["metrics"]["reconstruct.tasks"], 1);
}

TEST(Reconstruct, an_unknown_or_absent_component_is_an_error) {
  TempDir dir;
  write_file(dir / "p.yaml", pipeline("  - reconstruct: { shape: bicycle-02, segment: sadle }\n"));
  auto r = run_cohandle("run --quiet --out out p.yaml", dir.path().string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("p.yaml:11:18: error: tasks[0] (reconstruct on 'bicycle-02'): unknown segment 'sadle' (did you mean 'saddle'?)"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
  write_file(dir / "v.yaml", pipeline("  - reconstruct: { shape: bicycle-02 }\n"));
  auto v = run_cohandle("validate v.yaml", dir.path().string());
  EXPECT_EQ(v.exit_code, 2);
  EXPECT_NE(v.err.find("tasks[0].reconstruct: missing 'segment'"), std::string::npos) << v.err;
}
