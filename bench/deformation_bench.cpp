// The fem deformer's speed on generated cars of about 10k, 50k and 200k vertices: precomputation
// (meshing, vulnerability, assembly, embedding), the drag update (same handles, new values:
// solve + embedding) and the first edit of a new handle (including the refactorisation), and,
// on the same model and a comparable handle, one iteration of CGAL's Surface_mesh_deformation
// (SRE_ARAP). Segments from the generator's part labels (given-labels), volumes from
// primitive-fit. The fem's triangular solves are compared with the time of reading their CHOLMOD
// factor at the machine's measured memory read bandwidth. Usage: deformation_bench [density ...]
// (default 5 25 100).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_deformation.h>

#include "cohandle/core/parallel.h"
#include "cohandle/generate/generator.h"
#include "cohandle/plugin/plugin_host.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/deformer.h"
#include "cohandle/stages/segmenter.h"

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// CPU time of the calling thread: on a loaded machine the wall clock also counts time the thread
// waited for a core.
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1000.0 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) / 1e6;
}

double median(std::vector<double> x) {
  std::sort(x.begin(), x.end());
  return x.empty() ? 0.0 : x[x.size() / 2];
}

// The number after `key` in a deformer's message (the fem plugin reports its factor's size and
// the time of its triangular solves there); -1 when the message has none.
double message_figure(const std::string& message, const std::string& key) {
  const std::size_t at = message.find(key);
  if (at == std::string::npos) return -1.0;
  return std::strtod(message.c_str() + at + key.size(), nullptr);
}

// Memory read bandwidth in GB/s (1e9 bytes per second): the best of `runs` passes summing a
// buffer of `bytes` (far larger than the caches), four independent sums so that the loop is
// bound by the loads, not by the additions' latency.
double read_bandwidth_gbs(std::size_t bytes, int runs) {
  std::vector<double> buffer(bytes / sizeof(double));
  for (std::size_t i = 0; i < buffer.size(); ++i) buffer[i] = static_cast<double>(i % 1024);
  double best = 0.0;
  volatile double sink = 0.0;
  for (int r = 0; r < runs; ++r) {
    const auto start = Clock::now();
    double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;
    const std::size_t n = buffer.size() & ~static_cast<std::size_t>(3);
    for (std::size_t i = 0; i < n; i += 4) {
      s0 += buffer[i];
      s1 += buffer[i + 1];
      s2 += buffer[i + 2];
      s3 += buffer[i + 3];
    }
    const double seconds = ms_since(start) / 1000.0;
    sink = sink + s0 + s1 + s2 + s3;
    best = std::max(best, static_cast<double>(n * sizeof(double)) / seconds / 1e9);
  }
  return best;
}

struct Row {
  int vertices = 0;
  int tets = 0;
  int outside = 0;
  double precompute_s = 0.0;
  double drag_ms = 0.0;
  double first_ms = 0.0;
  double drag_cpu_ms = 0.0;
  double first_cpu_ms = 0.0;
  double solve_ms = -1.0;      ///< median time of the fem's two triangular solves in a drag (< 0: not reported)
  double factor_bytes = -1.0;  ///< size of the CHOLMOD factor those solves read
  double cgal_ms = -1.0;  ///< < 0 when CGAL could not build or deform the mesh
  double cgal_cpu_ms = -1.0;
  std::string cgal_note;
};

// The segment whose volume has the largest bounding box (the body), and its surfaces of largest
// and smallest centroid y (top and bottom): the handle and its anchor.
struct HandlePair {
  int segment = 0;
  int handle = 0;
  int anchor = 0;
};

std::vector<HandlePair> handle_pairs(const cohandle::Abstraction& a) {
  std::vector<HandlePair> pairs;
  int body = 0;
  double best = -1.0;
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    const auto& V = a.segments[i].volume.V;
    const double size = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
    if (size > best) {
      best = size;
      body = static_cast<int>(i);
    }
  }
  const auto& s = a.segments[static_cast<std::size_t>(body)];
  // One pair per axis: the surfaces with the largest and smallest centroid coordinate.
  for (int axis : {1, 2, 0}) {
    HandlePair p;
    p.segment = body;
    double hi = -1e9, lo = 1e9;
    for (std::size_t k = 0; k < s.surfaces.size(); ++k) {
      const double c = s.surfaces[k].centroid(axis);
      if (c > hi) {
        hi = c;
        p.handle = static_cast<int>(k);
      }
      if (c < lo) {
        lo = c;
        p.anchor = static_cast<int>(k);
      }
    }
    if (p.handle != p.anchor) pairs.push_back(p);
  }
  return pairs;
}

cohandle::DeformRequest request_for(const HandlePair& p, const Eigen::Vector3d& t) {
  cohandle::SurfaceTarget handle;
  handle.segment_index = p.segment;
  handle.surface = p.handle;
  handle.transform = Eigen::Translation3d(t);
  cohandle::SurfaceTarget anchor;
  anchor.segment_index = p.segment;
  anchor.surface = p.anchor;
  anchor.role = cohandle::HandleRole::Anchored;
  return {{handle, anchor}};
}

using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;

// One SRE_ARAP iteration of CGAL on the whole model, with the original vertices of the handle's
// support faces as control vertices (moved by `t`) and those of the anchor's as fixed; the ROI is
// every vertex. The mesh is the polygon soup repaired and oriented by CGAL (a model with
// non-manifold parts may lose some faces there); returns the median over `runs` iterations.
double cgal_arap_iteration_ms(const cohandle::Shape& shape, const cohandle::Surface& handle,
                              const cohandle::Surface& anchor, const Eigen::Vector3d& t, int runs,
                              std::string& note, double& cpu_ms) {
  namespace PMP = CGAL::Polygon_mesh_processing;
  std::vector<Kernel::Point_3> points;
  std::vector<std::vector<std::size_t>> polygons;
  for (Eigen::Index v = 0; v < shape.mesh.V.rows(); ++v) {
    points.emplace_back(shape.mesh.V(v, 0), shape.mesh.V(v, 1), shape.mesh.V(v, 2));
  }
  for (Eigen::Index f = 0; f < shape.mesh.F.rows(); ++f) {
    polygons.push_back({static_cast<std::size_t>(shape.mesh.F(f, 0)), static_cast<std::size_t>(shape.mesh.F(f, 1)),
                        static_cast<std::size_t>(shape.mesh.F(f, 2))});
  }
  // Which input point is a control or fixed vertex, by position (repair may renumber points).
  std::set<std::array<double, 3>> control_points, fixed_points;
  for (int f : handle.support_faces)
    for (int k = 0; k < 3; ++k) {
      const auto p = shape.mesh.V.row(shape.mesh.F(f, k));
      control_points.insert({p(0), p(1), p(2)});
    }
  for (int f : anchor.support_faces)
    for (int k = 0; k < 3; ++k) {
      const auto p = shape.mesh.V.row(shape.mesh.F(f, k));
      fixed_points.insert({p(0), p(1), p(2)});
    }
  PMP::repair_polygon_soup(points, polygons);
  PMP::orient_polygon_soup(points, polygons);
  SurfaceMesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  note = std::to_string(mesh.number_of_vertices()) + " of " + std::to_string(shape.mesh.V.rows()) +
         " vertices in CGAL's mesh";
  using Deformation = CGAL::Surface_mesh_deformation<SurfaceMesh, CGAL::Default, CGAL::Default, CGAL::SRE_ARAP>;
  Deformation deformation(mesh);
  deformation.insert_roi_vertices(vertices(mesh).begin(), vertices(mesh).end());
  std::vector<SurfaceMesh::Vertex_index> controls;
  int fixed = 0;
  for (auto v : vertices(mesh)) {
    const auto& p = mesh.point(v);
    const std::array<double, 3> key = {p.x(), p.y(), p.z()};
    if (control_points.count(key)) {
      deformation.insert_control_vertex(v);
      controls.push_back(v);
    } else if (fixed_points.count(key)) {
      deformation.insert_control_vertex(v);
      ++fixed;
    }
  }
  if (controls.empty() || fixed == 0 || !deformation.preprocess()) {
    note += "; preprocess failed or no control vertices";
    return -1.0;
  }
  std::vector<double> times, cpu;
  for (int r = 0; r < runs; ++r) {
    const double s = static_cast<double>(r + 1) / runs;
    for (auto v : controls) {
      const auto& p0 = mesh.point(v);
      deformation.set_target_position(v, Kernel::Point_3(p0.x() + s * t(0), p0.y() + s * t(1), p0.z() + s * t(2)));
    }
    const auto start = Clock::now();
    const double c0 = thread_cpu_ms();
    deformation.deform(1, 0.0);
    cpu.push_back(thread_cpu_ms() - c0);
    times.push_back(ms_since(start));
  }
  cpu_ms = median(cpu);
  return median(times);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> densities = {5.0, 25.0, 100.0};
  if (argc > 1) {
    densities.clear();
    for (int i = 1; i < argc; ++i) densities.push_back(std::atof(argv[i]));
  }
  cohandle::PluginHost::Options host_options;
  host_options.search_path = cohandle::plugin_search_path({});
  cohandle::PluginHost host(host_options);
  auto segmenter = std::dynamic_pointer_cast<cohandle::Segmenter>(
      host.create(cohandle::StageKind::Segment, "given-labels", {{"missing", "error"}, {"single_segment_name", "whole"}}));
  auto abstractor = std::dynamic_pointer_cast<cohandle::Abstractor>(
      host.create(cohandle::StageKind::Abstract, "primitive-fit", nlohmann::json::object()));
  // A cache of one factorisation per segment, so that alternating handles always refactorises.
  auto deformer = std::dynamic_pointer_cast<cohandle::Deformer>(
      host.create(cohandle::StageKind::Deform, "fem", {{"factorization_cache", 1}}));

  std::vector<Row> rows;
  for (double density : densities) {
    cohandle::GenerateOptions g;
    g.family = "cars";
    g.count = 1;
    g.seed = 1;
    g.density = density;
    g.threads = 1;
    const cohandle::Collection collection = cohandle::generate_collection(g);
    cohandle::StageContext context;
    context.threads = 1;
    const cohandle::Segmentation segmentation = segmenter->segment(collection, context);
    const cohandle::Shape& shape = collection.shapes.front();
    const cohandle::ShapeSegmentation& seg = segmentation.shapes.front();
    const cohandle::Abstraction abstraction = abstractor->abstract(shape, seg, segmentation.segment_names, context);

    Row row;
    row.vertices = static_cast<int>(shape.mesh.V.rows());
    const auto start = Clock::now();
    auto session = deformer->prepare(shape, seg, segmentation.segment_names, abstraction, context);
    row.precompute_s = ms_since(start) / 1000.0;

    const std::vector<HandlePair> pairs = handle_pairs(abstraction);
    const int drags = 40;
    std::vector<double> drag, first, drag_cpu, first_cpu, triangular;
    cohandle::DeformResult last;
    session->deform(request_for(pairs.front(), {0, 0.001, 0}), context);  // factorise
    for (int k = 1; k <= drags; ++k) {
      const auto t0 = Clock::now();
      const double c0 = thread_cpu_ms();
      last = session->deform(request_for(pairs.front(), {0, 0.02 * k / drags, 0}), context);
      drag_cpu.push_back(thread_cpu_ms() - c0);
      drag.push_back(ms_since(t0));
      triangular.push_back(message_figure(last.message, "triangular solves ms "));
    }
    for (int k = 0; k < 12; ++k) {
      const HandlePair& p = pairs[static_cast<std::size_t>(k + 1) % pairs.size()];
      const auto t0 = Clock::now();
      const double c0 = thread_cpu_ms();
      const cohandle::DeformResult r = session->deform(request_for(p, {0.01, 0.01, 0.01}), context);
      first_cpu.push_back(thread_cpu_ms() - c0);
      first.push_back(ms_since(t0));
      if (r.factorizations == 0 && pairs.size() > 1) std::fprintf(stderr, "warning: first edit reused a factorisation\n");
    }
    std::printf("last drag (%d vertices, %.3f ms inside deform): %s\n", row.vertices, 1000.0 * last.solve_seconds,
                last.message.c_str());
    row.drag_ms = median(drag);
    row.first_ms = median(first);
    row.drag_cpu_ms = median(drag_cpu);
    row.solve_ms = median(triangular);
    row.factor_bytes = message_figure(last.message, "factor bytes ");
    row.first_cpu_ms = median(first_cpu);
    row.tets = last.tets;
    row.outside = last.outside_vertices;
    const auto& body = abstraction.segments[static_cast<std::size_t>(pairs.front().segment)];
    row.cgal_ms = cgal_arap_iteration_ms(shape, body.surfaces[static_cast<std::size_t>(pairs.front().handle)],
                                         body.surfaces[static_cast<std::size_t>(pairs.front().anchor)],
                                         Eigen::Vector3d(0, 0.02, 0), 5, row.cgal_note, row.cgal_cpu_ms);
    rows.push_back(row);
  }

  // Precomputation of a 20-model collection (density 5, about 10k vertices a model), the models in
  // parallel on all cores, one thread each.
  double collection_s = 0.0;
  {
    cohandle::GenerateOptions g;
    g.family = "cars";
    g.count = 20;
    g.seed = 1;
    g.density = 5.0;
    g.threads = 0;
    const cohandle::Collection collection = cohandle::generate_collection(g);
    cohandle::StageContext one;
    one.threads = 1;
    const cohandle::Segmentation segmentation = segmenter->segment(collection, one);
    std::vector<cohandle::Abstraction> abstractions(collection.shapes.size());
    cohandle::parallel_for(collection.shapes.size(), 0, [&](std::size_t i) {
      abstractions[i] = abstractor->abstract(collection.shapes[i], segmentation.shapes[i], segmentation.segment_names, one);
    });
    const auto start = Clock::now();
    cohandle::parallel_for(collection.shapes.size(), 0, [&](std::size_t i) {
      deformer->prepare(collection.shapes[i], segmentation.shapes[i], segmentation.segment_names, abstractions[i], one);
    });
    collection_s = ms_since(start) / 1000.0;
  }

  // The triangular solves against the memory-bandwidth bound of reading their factor twice
  // (forward and back substitution each read all of L once).
  const double bandwidth = read_bandwidth_gbs(std::size_t(512) << 20, 7);
  std::printf("memory read bandwidth (best of 7 passes over 512 MiB): %.2f GB/s\n", bandwidth);
  std::printf("%10s %12s %14s %16s %8s\n", "vertices", "factor_MB", "solve_ms", "bound_ms", "ratio");
  for (const Row& r : rows) {
    if (r.factor_bytes < 0 || r.solve_ms < 0) continue;
    const double bound_ms = 2.0 * r.factor_bytes / (bandwidth * 1e9) * 1e3;
    // The same read loop over a buffer of the factor's size: what the caches give when L stays in them.
    const double cached = read_bandwidth_gbs(static_cast<std::size_t>(r.factor_bytes), 200);
    std::printf("%10d %12.3f %14.4f %16.4f %8.2f   (a %.2f MB buffer reads at %.2f GB/s: bound %.4f ms)\n", r.vertices,
                r.factor_bytes / 1e6, r.solve_ms, bound_ms, r.solve_ms / bound_ms, r.factor_bytes / 1e6, cached,
                2.0 * r.factor_bytes / (cached * 1e9) * 1e3);
  }

  std::printf("%10s %8s %8s %14s %10s %10s %14s %14s %14s %9s  %s\n", "vertices", "tets", "outside", "precompute_s",
              "drag_ms", "drag_cpu", "first_edit_ms", "first_cpu", "cgal_arap_ms", "speedup", "cgal mesh");
  for (const Row& r : rows) {
    std::printf("%10d %8d %8d %14.3f %10.3f %10.3f %14.3f %14.3f %14.3f %9.1f  %s\n", r.vertices, r.tets, r.outside,
                r.precompute_s, r.drag_ms, r.drag_cpu_ms, r.first_ms, r.first_cpu_ms, r.cgal_ms,
                r.cgal_ms > 0 ? r.cgal_ms / r.drag_ms : 0.0, r.cgal_note.c_str());
  }
  std::printf("20 cars at density 5, prepared on %d threads: %.3f s\n", cohandle::resolve_threads(0), collection_s);
  std::printf("deform.precompute_seconds.20models=%.4f\n", collection_s);
  std::printf("deform.bandwidth_gbs=%.3f\n", bandwidth);
  for (const Row& r : rows) {
    if (r.factor_bytes >= 0 && r.solve_ms >= 0) {
      const double bound_ms = 2.0 * r.factor_bytes / (bandwidth * 1e9) * 1e3;
      std::printf("deform.solve_ms.%d=%.5f\n", r.vertices, r.solve_ms);
      std::printf("deform.factor_mb.%d=%.4f\n", r.vertices, r.factor_bytes / 1e6);
      std::printf("deform.solve_bound_ms.%d=%.5f\n", r.vertices, bound_ms);
      std::printf("deform.solve_bound_ratio.%d=%.3f\n", r.vertices, r.solve_ms / bound_ms);
    }
    std::printf("deform.drag_ms_median.%d=%.4f\n", r.vertices, r.drag_ms);
    std::printf("deform.first_edit_ms_median.%d=%.4f\n", r.vertices, r.first_ms);
    std::printf("deform.precompute_seconds.%d=%.4f\n", r.vertices, r.precompute_s);
    std::printf("deform.drag_cpu_ms_median.%d=%.4f\n", r.vertices, r.drag_cpu_ms);
    std::printf("deform.first_edit_cpu_ms_median.%d=%.4f\n", r.vertices, r.first_cpu_ms);
    if (r.cgal_ms > 0) {
      std::printf("deform.cgal_arap_iteration_ms.%d=%.4f\n", r.vertices, r.cgal_ms);
      std::printf("deform.speedup_vs_cgal_arap.%d=%.2f\n", r.vertices, r.cgal_ms / r.drag_ms);
      std::printf("deform.cgal_arap_iteration_cpu_ms.%d=%.4f\n", r.vertices, r.cgal_cpu_ms);
      std::printf("deform.speedup_vs_cgal_arap_cpu.%d=%.2f\n", r.vertices, r.cgal_cpu_ms / r.drag_cpu_ms);
    }
  }
  return 0;
}
