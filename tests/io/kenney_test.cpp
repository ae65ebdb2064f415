// The shared kenney-cars collection: every model loads and its OBJ groups give exactly the
// per-part triangle counts recorded in parts_manifest.tsv.
#include <fstream>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "cohandle/io/mesh_io.h"
#include "support/build_paths.h"

using namespace cohandle;

namespace {

struct ManifestRow {
  std::string model;
  long vertices = 0;
  long triangles = 0;
  std::map<std::string, long> parts;
};

std::vector<ManifestRow> read_manifest(const std::string& path) {
  std::ifstream in(path);
  std::vector<ManifestRow> rows;
  std::string line;
  std::getline(in, line);  // column names
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream columns(line);
    ManifestRow row;
    std::string is_vehicle, vertices, triangles, parts;
    std::getline(columns, row.model, '\t');
    std::getline(columns, is_vehicle, '\t');
    std::getline(columns, vertices, '\t');
    std::getline(columns, triangles, '\t');
    std::getline(columns, parts, '\t');
    row.vertices = std::stol(vertices);
    row.triangles = std::stol(triangles);
    std::istringstream entries(parts);
    std::string entry;
    while (std::getline(entries, entry, ';')) {
      const std::size_t colon = entry.rfind(':');
      row.parts[entry.substr(0, colon)] = std::stol(entry.substr(colon + 1));
    }
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(KenneyCars, every_model_matches_the_parts_manifest) {
  const std::string folder = std::string(COHANDLE_SHARED_DATA_DIR) + "/kenney-cars";
  const std::vector<ManifestRow> rows = read_manifest(folder + "/parts_manifest.tsv");
  ASSERT_EQ(rows.size(), 20u) << "manifest not found or incomplete in " << folder;
  for (const ManifestRow& row : rows) {
    SCOPED_TRACE(row.model);
    const Mesh mesh = read_mesh(folder + "/" + row.model + ".obj");
    EXPECT_EQ(mesh.V.rows(), row.vertices);
    EXPECT_EQ(mesh.F.rows(), row.triangles);
    ASSERT_EQ(mesh.labels.size(), static_cast<std::size_t>(mesh.F.rows()));
    std::map<std::string, long> counts;
    for (const std::string& label : mesh.labels) ++counts[label];
    EXPECT_EQ(counts, row.parts);
    EXPECT_TRUE(mesh.V.allFinite());
    EXPECT_GE(mesh.F.minCoeff(), 0);
    EXPECT_LT(mesh.F.maxCoeff(), mesh.V.rows());
  }
}
