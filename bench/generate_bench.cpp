// Time to build one model per family at densities 1, 10 and 100.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cohandle/generate/generator.h"

int main() {
  struct Row {
    std::string family;
    int density;
    long vertices, faces;
    double ms;
  };
  std::vector<Row> rows;
  for (const std::string& family : cohandle::family_names()) {
    const auto parameters = cohandle::sample_parameters(family, 1, 0);
    for (int density : {1, 10, 100}) {
      std::vector<int> face_surface;
      const auto start = std::chrono::steady_clock::now();
      const cohandle::Mesh mesh = cohandle::build_model(family, parameters, density, &face_surface);
      const auto stop = std::chrono::steady_clock::now();
      rows.push_back({family, density, static_cast<long>(mesh.V.rows()), static_cast<long>(mesh.F.rows()),
                      std::chrono::duration<double, std::milli>(stop - start).count()});
    }
  }
  std::printf("%-10s %8s %10s %10s %10s\n", "family", "density", "vertices", "faces", "ms");
  for (const Row& r : rows)
    std::printf("%-10s %8d %10ld %10ld %10.2f\n", r.family.c_str(), r.density, r.vertices, r.faces, r.ms);
  for (const Row& r : rows) {
    const std::string key = "generate." + r.family + ".d" + std::to_string(r.density);
    std::printf("%s.vertices=%ld\n%s.faces=%ld\n%s.ms=%.3f\n", key.c_str(), r.vertices, key.c_str(), r.faces,
                key.c_str(), r.ms);
  }
  return 0;
}
