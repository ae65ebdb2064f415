// Mesh I/O throughput: the kenney-cars OBJ models, and a large generated grid written and read
// back as OBJ, PLY and GLB. Usage: io_bench [repetitions] [grid side] [kenney folder]
// The kenney folder defaults to $COHANDLE_SHARED_DATA_DIR/kenney-cars, else to the shared data
// beside the source tree.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "support/build_paths.h"


using namespace cohandle;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A wavy height field: side x side vertices, 2 (side-1)^2 triangles, labelled in four quadrants.
Mesh grid(int side) {
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(side) * side, 3);
  for (int i = 0; i < side; ++i) {
    for (int j = 0; j < side; ++j) {
      const double x = i / double(side - 1), y = j / double(side - 1);
      m.V.row(static_cast<Eigen::Index>(i) * side + j) << x, y, 0.05 * std::sin(20 * x) * std::cos(17 * y);
    }
  }
  m.F.resize(2 * static_cast<Eigen::Index>(side - 1) * (side - 1), 3);
  m.labels.resize(static_cast<std::size_t>(m.F.rows()));
  Eigen::Index f = 0;
  for (int i = 0; i + 1 < side; ++i) {
    for (int j = 0; j + 1 < side; ++j) {
      const int a = i * side + j, b = a + side;
      const std::string label = std::string(i < side / 2 ? "south" : "north") + (j < side / 2 ? "-west" : "-east");
      m.labels[static_cast<std::size_t>(f)] = label;
      m.F.row(f++) << a, b, a + 1;
      m.labels[static_cast<std::size_t>(f)] = label;
      m.F.row(f++) << a + 1, b, b + 1;
    }
  }
  return m;
}

struct Row {
  std::string name;
  double megabytes = 0;   // per repetition
  double triangles = 0;   // per repetition
  double seconds = 0;     // per repetition
};

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const int side = argc > 2 ? std::max(2, std::atoi(argv[2])) : 700;
  const char* shared = std::getenv("COHANDLE_SHARED_DATA_DIR");
  const std::string kenney = argc > 3 ? std::string(argv[3])
                                      : (shared != nullptr ? std::string(shared)
                                                           : std::string(COHANDLE_SHARED_DATA_DIR)) +
                                            "/kenney-cars";
  std::vector<Row> rows;
  try {
    Row cars{"kenney obj read", 0, 0, 0};
    int models = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kenney)) {
      if (entry.path().extension() != ".obj") continue;
      ++models;
      cars.megabytes += entry.file_size() / 1e6;
      const auto start = std::chrono::steady_clock::now();
      Eigen::Index triangles = 0;
      for (int r = 0; r < repetitions; ++r) triangles = read_mesh(entry.path().string()).F.rows();
      cars.seconds += seconds_since(start) / repetitions;
      cars.triangles += static_cast<double>(triangles);
    }
    if (models == 0) {
      std::fprintf(stderr, "no .obj models in %s (pass the kenney-cars folder as the third argument)\n", kenney.c_str());
      return 2;
    }
    rows.push_back(cars);

    const Mesh mesh = grid(side);
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "cohandle-io-bench";
    std::filesystem::create_directories(dir);
    for (const char* ext : {"obj", "ply", "glb"}) {
      const std::string path = (dir / (std::string("grid.") + ext)).string();
      Row write{std::string("grid ") + ext + " write", 0, static_cast<double>(mesh.F.rows()), 0};
      Row read{std::string("grid ") + ext + " read", 0, static_cast<double>(mesh.F.rows()), 0};
      for (int r = 0; r < repetitions; ++r) {
        auto start = std::chrono::steady_clock::now();
        write_mesh(path, mesh);
        write.seconds += seconds_since(start) / repetitions;
        start = std::chrono::steady_clock::now();
        const Mesh back = read_mesh(path);
        read.seconds += seconds_since(start) / repetitions;
        if (back.F.rows() != mesh.F.rows()) {
          std::fprintf(stderr, "%s: read %ld triangles, wrote %ld\n", path.c_str(), long(back.F.rows()),
                       long(mesh.F.rows()));
          return 1;
        }
      }
      write.megabytes = read.megabytes = std::filesystem::file_size(path) / 1e6;
      rows.push_back(write);
      rows.push_back(read);
      std::filesystem::remove(path);
    }
    std::filesystem::remove(dir);
  } catch (const Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }

  std::printf("mesh I/O, %d repetitions, grid %dx%d (%ld triangles)\n\n", repetitions, side, side,
              long(2L * (side - 1) * (side - 1)));
  std::printf("%-18s %10s %12s %10s %14s\n", "case", "MB", "triangles", "ms", "MB/s");
  for (const Row& r : rows) {
    std::printf("%-18s %10.2f %12.0f %10.2f %14.1f\n", r.name.c_str(), r.megabytes, r.triangles, 1e3 * r.seconds,
                r.megabytes / r.seconds);
  }
  std::printf("\n");
  for (const Row& r : rows) {
    std::string key = r.name;
    for (char& c : key) {
      if (c == ' ') c = '_';
    }
    std::printf("io.%s_mb_per_s=%.3f\n", key.c_str(), r.megabytes / r.seconds);
    std::printf("io.%s_mtri_per_s=%.3f\n", key.c_str(), r.triangles / r.seconds / 1e6);
  }
  std::printf("io.obj_read_mb_per_s=%.3f\n", rows[0].megabytes / rows[0].seconds);
  return 0;
}
