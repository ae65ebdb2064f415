// ARAP core speed on generated cars of about 10k and 50k vertices: the factorisation (once per
// set of fixed vertices) and one local/global iteration (median over repeated solves).
//
// The edit: vertices within 5% of the length from the rear stay, those within 5% from the front
// move up by 2% of the diagonal; parts with neither stay at rest and cost nothing. The iteration is
// timed by the wall clock (2 threads) and by the process's CPU time (the work, summed over threads,
// less sensitive to a shared machine).
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <string>
#include <vector>

#include "cohandle/generate/generator.h"
#include "cohandle/geometry/arap.h"

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main() {
  struct Row {
    std::string label;
    double density;
    long vertices, free, fixed;
    double factorise_ms, iteration_ms, iteration_cpu_ms;
  };
  std::vector<Row> rows;
  const auto parameters = cohandle::sample_parameters("cars", 1, 0);
  for (const auto& [label, density] : std::vector<std::pair<std::string, double>>{{"10k", 5.0}, {"50k", 25.0}}) {
    std::vector<int> face_surface;
    cohandle::Mesh mesh = cohandle::build_model("cars", parameters, density, &face_surface);
    // The generator works in metres; ARAP is scale-free, but the tolerance is relative anyway.
    const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
    int length_axis = 0;
    for (int k = 1; k < 3; ++k) {
      if (hi[k] - lo[k] > hi[length_axis] - lo[length_axis]) length_axis = k;
    }
    const double length = hi[length_axis] - lo[length_axis];
    const double lift = 0.02 * (hi - lo).norm();
    std::vector<int> fixed;
    std::vector<Eigen::RowVector3d> targets;
    for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
      const double t = (mesh.V(v, length_axis) - lo[length_axis]) / length;
      if (t < 0.05) {
        fixed.push_back(static_cast<int>(v));
        targets.push_back(mesh.V.row(v));
      } else if (t > 0.95) {
        fixed.push_back(static_cast<int>(v));
        Eigen::RowVector3d p = mesh.V.row(v);
        p[(length_axis + 1) % 3] += lift;
        targets.push_back(p);
      }
    }
    cohandle::MatrixX3d positions(static_cast<Eigen::Index>(targets.size()), 3);
    for (std::size_t k = 0; k < targets.size(); ++k) positions.row(static_cast<Eigen::Index>(k)) = targets[k];

    cohandle::ArapOptions options;
    options.tolerance = 0.0;
    options.max_iterations = 10;
    options.threads = 2;
    const auto start = std::chrono::steady_clock::now();
    cohandle::ArapSolver solver(mesh, fixed, options);
    const double factorise_ms = ms_since(start);
    std::vector<double> per_iteration, per_iteration_cpu;
    for (int repeat = 0; repeat < 7; ++repeat) {
      const auto solve_start = std::chrono::steady_clock::now();
      const std::clock_t cpu_start = std::clock();
      const cohandle::ArapSolver::Result r = solver.solve(positions);
      per_iteration_cpu.push_back(1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC / r.iterations);
      per_iteration.push_back(ms_since(solve_start) / r.iterations);
    }
    rows.push_back({label, density, static_cast<long>(mesh.V.rows()), solver.free_vertex_count(),
                    static_cast<long>(fixed.size()), factorise_ms, median(per_iteration), median(per_iteration_cpu)});
  }
  std::printf("%-6s %8s %10s %10s %8s %14s %14s %16s\n", "model", "density", "vertices", "free", "fixed",
              "factorise ms", "iteration ms", "iteration cpu ms");
  for (const Row& r : rows) {
    std::printf("%-6s %8.1f %10ld %10ld %8ld %14.2f %14.3f %16.3f\n", r.label.c_str(), r.density, r.vertices, r.free,
                r.fixed, r.factorise_ms, r.iteration_ms, r.iteration_cpu_ms);
  }
  for (const Row& r : rows) {
    std::printf("deform.arap_vertices.%s=%ld\n", r.label.c_str(), r.vertices);
    std::printf("deform.arap_factorise_ms.%s=%.3f\n", r.label.c_str(), r.factorise_ms);
    std::printf("deform.arap_iteration_ms.%s=%.3f\n", r.label.c_str(), r.iteration_ms);
    std::printf("deform.arap_iteration_cpu_ms.%s=%.3f\n", r.label.c_str(), r.iteration_cpu_ms);
  }
  return 0;
}
