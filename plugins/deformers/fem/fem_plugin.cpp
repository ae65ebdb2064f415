// The fem deformer (YK14 §5): per segment a TetGen mesh of its abstraction volume, YK14's
// anisotropic vulnerability material, the stiffness K assembled once, CHOLMOD factorisations of
// the free block cached per set of constrained vertices, the original vertices embedded by
// barycentric coordinates, and ARAP for the vertices outside every volume.
// docs/deformation.md describes the method, its parameters and its figures.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <list>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "cohandle/core/format_number.h"
#include "cohandle/core/parallel.h"
#include "cohandle/error.h"
#include "cohandle/plugin/manifest.h"
#include "cohandle/stages/deformer.h"
#include "fem_stiffness.h"
#include "outside_vertices.h"
#include "tet_locator.h"
#include "tet_mesh.h"
#include "vulnerability.h"

namespace cohandle::fem {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The plugin's parameters (YAML keys = field names).
struct FemOptions {
  std::string material = "vulnerability";  ///< "vulnerability" (YK14) or "homogeneous" (E = 1, G = 1/2)
  TetMeshOptions mesh;                      ///< quality_ratio, max_tet_volume, keep_boundary
  double feature_radius = 0.02;             ///< vulnerability neighbourhood, fraction of the bbox diagonal
  double min_vulnerability = 0.1;           ///< floor of E so that K_ff stays positive definite; (0, 1]
  double embed_tolerance = 0.01;            ///< vertices this close outside a volume use the nearest tet
  int factorization_cache = 4;              ///< factorisations kept per segment (least recently used goes)
  int arap_iterations = 3;                  ///< ARAP iterations for the vertices outside every volume
};

/// Eigen's CHOLMOD wrapper with the size of its factor L.
class Cholmod : public Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>> {
 public:
  /// Bytes a triangular solve reads from L: its values (8 each) and row indices (4 or 8): for a
  /// supernodal factor the supernodes' dense blocks (xsize) and index lists (ssize), for a
  /// simplicial one nzmax entries and the column pointers. 0 before a factorisation.
  double factor_bytes() const {
    const cholmod_factor* L = m_cholmodFactor;
    if (L == nullptr) return 0.0;
    const double index = L->itype == CHOLMOD_LONG ? 8.0 : 4.0;
    if (L->is_super) return 8.0 * static_cast<double>(L->xsize) + index * static_cast<double>(L->ssize);
    return (8.0 + index) * static_cast<double>(L->nzmax) + index * static_cast<double>(L->n + 1);
  }
  bool supernodal() const { return m_cholmodFactor != nullptr && m_cholmodFactor->is_super != 0; }
};

/// One factorisation of K_ff for one set of constrained tet vertices.
struct Factor {
  std::vector<int> constrained;  ///< sorted tet vertices
  std::vector<int> free_slot;    ///< per tet vertex its index among the free ones, -1 if constrained
  Eigen::SparseMatrix<double> K_fc;
  Cholmod llt;
};

/// Everything about one segment that does not depend on the edit.
struct SegmentModel {
  SegmentModel() = default;
  SegmentModel(const SegmentModel&) = delete;  // the factorisations are not copyable
  SegmentModel(SegmentModel&&) = default;
  SegmentModel& operator=(const SegmentModel&) = delete;
  SegmentModel& operator=(SegmentModel&&) = default;

  std::string where;  ///< "shape 'id', segment 'name'" for messages
  Mesh volume;
  std::vector<std::vector<int>> surface_faces;
  TetMesh mesh;
  std::vector<Eigen::Vector3d> tet_vulnerability;
  Eigen::SparseMatrix<double> K;
  double rest_volume = 0.0;
  std::vector<int> boundary_vertices;      ///< tet vertices on the volume's boundary
  std::vector<char> meshed;                ///< per tet vertex: 1 if it is a corner of a tetrahedron
  /// Per tet vertex its piece of the mesh (tetrahedra connected through shared vertices), -1 if
  /// unmeshed; each piece needs its own constraints, or its rigid motions make K_ff singular.
  std::vector<int> piece;
  int pieces = 0;
  std::list<std::unique_ptr<Factor>> cache;  ///< most recently used first
};

/// Where an original vertex sits: a tetrahedron of one segment model, or nowhere (-1).
struct Embedding {
  int model = -1;
  int tet = -1;
  Eigen::Vector4d weights = Eigen::Vector4d::Zero();
};

class FemSession : public DeformSession {
 public:
  FemSession(const FemOptions& options, std::string shape_id) : options_(options), shape_id_(std::move(shape_id)) {}
  DeformResult deform(const DeformRequest& request, const StageContext& context) override;

  FemOptions options_;
  std::string shape_id_;
  Mesh original_;
  std::vector<int> abstraction_to_model;  ///< per Abstraction::segments entry its model
  std::vector<SegmentModel> models;
  std::vector<Embedding> embedding;
  std::vector<Eigen::Vector3d> vertex_vulnerability_;
  /// Original-mesh edges of salient regions (vulnerability >= 0.3) and their weights.
  std::vector<std::array<int, 2>> salient_edges;
  std::vector<double> salient_weights;
  std::vector<double> salient_rest;    ///< rest length of each salient edge
  double salient_weight_sum = 0.0;     ///< of the salient edges with a positive rest length, in order
  std::unique_ptr<OutsideVertices> outside;
  double precompute_seconds = 0.0;
};

// ---------------------------------------------------------------------------------------------
// prepare

void build_segment(SegmentModel& model, const SegmentAbstraction& abstraction, const FemOptions& options) {
  model.volume = abstraction.volume;
  for (const Surface& s : abstraction.surfaces) model.surface_faces.push_back(s.faces);
  model.mesh = tetrahedralize_volume(model.volume, options.mesh, model.where);
  const TetMesh& m = model.mesh;
  const std::size_t n = static_cast<std::size_t>(m.V.rows());
  model.meshed.assign(n, 0);
  std::vector<int> parent(n);
  for (std::size_t v = 0; v < n; ++v) parent[v] = static_cast<int>(v);
  const auto root = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) v = parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
    return v;
  };
  for (int t = 0; t < m.T.rows(); ++t) {
    for (int k = 0; k < 4; ++k) {
      model.meshed[static_cast<std::size_t>(m.T(t, k))] = 1;
      const int a = root(m.T(t, 0)), b = root(m.T(t, k));
      if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
    }
  }
  model.piece.assign(n, -1);
  std::vector<int> piece_of_root(n, -1);
  for (std::size_t v = 0; v < n; ++v) {
    if (!model.meshed[v]) continue;
    int& p = piece_of_root[static_cast<std::size_t>(root(static_cast<int>(v)))];
    if (p < 0) p = model.pieces++;
    model.piece[v] = p;
  }
  for (std::size_t v = 0; v < n; ++v) {
    if (model.meshed[v] && !m.boundary_faces[v].empty()) model.boundary_vertices.push_back(static_cast<int>(v));
  }
  for (int t = 0; t < m.T.rows(); ++t) {
    model.rest_volume += signed_tet_volume(m.V.row(m.T(t, 0)).transpose(), m.V.row(m.T(t, 1)).transpose(),
                                           m.V.row(m.T(t, 2)).transpose(), m.V.row(m.T(t, 3)).transpose());
  }
}

// Mean edge length of a tet mesh: the sampling step for transferring vulnerabilities.
double mean_edge_length(const TetMesh& m) {
  double sum = 0.0;
  for (int t = 0; t < m.T.rows(); ++t) {
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) sum += (m.V.row(m.T(t, a)) - m.V.row(m.T(t, b))).norm();
  }
  return m.T.rows() > 0 ? sum / (6.0 * static_cast<double>(m.T.rows())) : 1.0;
}

class Fem : public Deformer {
 public:
  explicit Fem(const nlohmann::json& params) {
    options_.material = params.at("material").get<std::string>();
    options_.mesh.quality_ratio = params.at("quality_ratio").get<double>();
    options_.mesh.max_tet_volume = params.at("max_tet_volume").get<double>();
    options_.mesh.keep_boundary = params.at("keep_boundary").get<bool>();
    options_.feature_radius = params.at("feature_radius").get<double>();
    options_.min_vulnerability = params.at("min_vulnerability").get<double>();
    options_.embed_tolerance = params.at("embed_tolerance").get<double>();
    options_.factorization_cache = params.at("factorization_cache").get<int>();
    options_.arap_iterations = params.at("arap_iterations").get<int>();
  }

  std::unique_ptr<DeformSession> prepare(const Shape& shape, const ShapeSegmentation& segmentation,
                                         const std::vector<std::string>& segment_names, const Abstraction& abstraction,
                                         const StageContext& context) override;

 private:
  FemOptions options_;
};

std::unique_ptr<DeformSession> Fem::prepare(const Shape& shape, const ShapeSegmentation& segmentation,
                                            const std::vector<std::string>& segment_names,
                                            const Abstraction& abstraction, const StageContext& context) {
  const auto start = Clock::now();
  const Mesh& mesh = shape.mesh;
  if (segmentation.face_segment.size() != static_cast<std::size_t>(mesh.F.rows())) {
    throw InputError("shape '" + shape.id + "': the segmentation has " +
                     std::to_string(segmentation.face_segment.size()) + " face labels for " +
                     std::to_string(mesh.F.rows()) + " faces; segment the same mesh that is deformed");
  }
  auto session = std::make_unique<FemSession>(options_, shape.id);
  session->original_ = mesh;
  const int threads = std::max(1, context.threads);

  // Meshes and stiffness per segment volume.
  const std::size_t count = abstraction.segments.size();
  session->models.resize(count);
  session->abstraction_to_model.resize(count);
  std::vector<int> segment_model(segment_names.size(), -1);
  for (std::size_t i = 0; i < count; ++i) {
    const SegmentAbstraction& s = abstraction.segments[i];
    const std::string name = s.segment >= 0 && static_cast<std::size_t>(s.segment) < segment_names.size()
                                 ? segment_names[static_cast<std::size_t>(s.segment)]
                                 : "#" + std::to_string(s.segment);
    session->models[i].where = "shape '" + shape.id + "', segment '" + name + "'";
    if (s.segment < 0 || static_cast<std::size_t>(s.segment) >= segment_names.size()) {
      throw InputError(session->models[i].where + ": the abstraction names a segment the segmentation lacks");
    }
    if (segment_model[static_cast<std::size_t>(s.segment)] >= 0) {
      throw InputError(session->models[i].where + ": the abstraction has two volumes for this segment");
    }
    segment_model[static_cast<std::size_t>(s.segment)] = static_cast<int>(i);
    session->abstraction_to_model[i] = static_cast<int>(i);
  }
  parallel_for(count, threads, [&](std::size_t i) { build_segment(session->models[i], abstraction.segments[i], options_); });

  // Vulnerability of the original surface, per vertex.
  VulnerabilityOptions vopt;
  vopt.radius = options_.feature_radius;
  vopt.threads = threads;
  session->vertex_vulnerability_ = vertex_vulnerability(mesh.V, mesh.F, vopt);

  // Embedding: each vertex in a tetrahedron of the segment of the first face that uses it.
  const Eigen::Index nv = mesh.V.rows();
  std::vector<int> vertex_segment(static_cast<std::size_t>(nv), -1);
  for (Eigen::Index f = mesh.F.rows() - 1; f >= 0; --f) {
    for (int k = 0; k < 3; ++k) vertex_segment[static_cast<std::size_t>(mesh.F(f, k))] = segmentation.face_segment[static_cast<std::size_t>(f)];
  }
  std::vector<std::unique_ptr<TetLocator>> locators(count);
  for (std::size_t i = 0; i < count; ++i) {
    locators[i] = std::make_unique<TetLocator>(session->models[i].mesh.V, session->models[i].mesh.T);
  }
  session->embedding.assign(static_cast<std::size_t>(nv), Embedding{});
  parallel_for(static_cast<std::size_t>(nv), threads, [&](std::size_t v) {
    const int seg = vertex_segment[v];
    if (seg < 0 || static_cast<std::size_t>(seg) >= segment_model.size() || segment_model[static_cast<std::size_t>(seg)] < 0) return;
    const int model = segment_model[static_cast<std::size_t>(seg)];
    const TetLocator::Hit hit = locators[static_cast<std::size_t>(model)]->locate(
        mesh.V.row(static_cast<Eigen::Index>(v)).transpose(), options_.embed_tolerance);
    if (hit.tet < 0) return;
    session->embedding[v] = Embedding{model, hit.tet, hit.weights};
  });

  // Vulnerability per tetrahedron: the maximum over the original triangles meeting it (YK14 §5),
  // found by locating points of each triangle of the segment (its vertices through the
  // embedding, and a barycentric grid as fine as the tetrahedra for large triangles).
  std::vector<std::vector<int>> segment_faces(count);
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const int seg = segmentation.face_segment[static_cast<std::size_t>(f)];
    if (seg >= 0 && static_cast<std::size_t>(seg) < segment_model.size() && segment_model[static_cast<std::size_t>(seg)] >= 0) {
      segment_faces[static_cast<std::size_t>(segment_model[static_cast<std::size_t>(seg)])].push_back(static_cast<int>(f));
    }
  }
  parallel_for(count, threads, [&](std::size_t i) {
    SegmentModel& model = session->models[i];
    const TetMesh& m = model.mesh;
    model.tet_vulnerability.assign(static_cast<std::size_t>(m.T.rows()), Eigen::Vector3d::Zero());
    const double step = mean_edge_length(m);
    for (int f : segment_faces[i]) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) v += session->vertex_vulnerability_[static_cast<std::size_t>(mesh.F(f, k))];
      v /= 3.0;
      const auto meet = [&](int tet) {
        if (tet >= 0) model.tet_vulnerability[static_cast<std::size_t>(tet)] = model.tet_vulnerability[static_cast<std::size_t>(tet)].cwiseMax(v);
      };
      for (int k = 0; k < 3; ++k) {
        const Embedding& e = session->embedding[static_cast<std::size_t>(mesh.F(f, k))];
        if (e.model == static_cast<int>(i)) meet(e.tet);
      }
      const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose(), b = mesh.V.row(mesh.F(f, 1)).transpose(),
                            c = mesh.V.row(mesh.F(f, 2)).transpose();
      const double longest = std::max({(a - b).norm(), (b - c).norm(), (c - a).norm()});
      const int n = std::clamp(static_cast<int>(std::ceil(longest / step)), 1, 32);
      for (int p = 0; p <= n; ++p) {
        for (int q = 0; p + q <= n; ++q) {
          if ((p == n || q == n || p + q == 0) && n > 1) continue;  // the corners are done above
          const double u = static_cast<double>(p) / n, w = static_cast<double>(q) / n;
          const Eigen::Vector3d x = n == 1 ? Eigen::Vector3d((a + b + c) / 3.0) : Eigen::Vector3d((1.0 - u - w) * a + u * b + w * c);
          meet(locators[i]->locate(x, 0.0).tet);
        }
      }
    }
    std::vector<TetMaterial> materials(static_cast<std::size_t>(m.T.rows()));
    for (std::size_t t = 0; t < materials.size(); ++t) {
      if (options_.material == "homogeneous") {
        materials[t] = TetMaterial{};  // E = 1, G = 1/2: isotropic with Poisson ratio 0
      } else {
        materials[t] = vulnerability_material(model.tet_vulnerability[t].cwiseMax(options_.min_vulnerability));
      }
    }
    model.K = assemble_stiffness(m.V, m.T, materials);
  });

  // Salient edges of the original mesh, for the distortion figure.
  std::set<std::array<int, 2>> seen;
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = mesh.F(f, k), b = mesh.F(f, (k + 1) % 3);
      if (a == b) continue;
      const std::array<int, 2> e = {std::min(a, b), std::max(a, b)};
      const double w = 0.5 * (session->vertex_vulnerability_[static_cast<std::size_t>(a)].maxCoeff() +
                              session->vertex_vulnerability_[static_cast<std::size_t>(b)].maxCoeff());
      if (w >= 0.3 && seen.insert(e).second) {
        session->salient_edges.push_back(e);
        session->salient_weights.push_back(w);
        const double rest = (mesh.V.row(a) - mesh.V.row(b)).norm();
        session->salient_rest.push_back(rest);
        if (rest > 0.0) session->salient_weight_sum += w;
      }
    }
  }

  // Vertices outside every volume follow the embedded ones by ARAP.
  std::vector<char> embedded(static_cast<std::size_t>(nv), 0);
  for (std::size_t v = 0; v < embedded.size(); ++v) embedded[v] = session->embedding[v].tet >= 0 ? 1 : 0;
  session->outside = std::make_unique<OutsideVertices>(mesh, embedded, options_.arap_iterations, threads);

  session->precompute_seconds = seconds_since(start);
  return session;
}

// ---------------------------------------------------------------------------------------------
// deform

std::string target_name(std::size_t i) { return "target " + std::to_string(i); }

// Checks the request against the session's segments; throws InputError naming the bad target.
void check_request(const FemSession& s, const DeformRequest& request) {
  for (std::size_t i = 0; i < request.targets.size(); ++i) {
    const SurfaceTarget& t = request.targets[i];
    if (t.segment_index < 0 || static_cast<std::size_t>(t.segment_index) >= s.models.size()) {
      throw InputError("shape '" + s.shape_id_ + "', " + target_name(i) + ": segment_index " +
                       std::to_string(t.segment_index) + " is not in [0, " + std::to_string(s.models.size()) +
                       "); it indexes Abstraction::segments");
    }
    const SegmentModel& m = s.models[static_cast<std::size_t>(t.segment_index)];
    if (t.surface < 0 || static_cast<std::size_t>(t.surface) >= m.surface_faces.size()) {
      throw InputError(m.where + ", " + target_name(i) + ": surface " + std::to_string(t.surface) + " is not in [0, " +
                       std::to_string(m.surface_faces.size()) + ")");
    }
    if (!t.transform.matrix().allFinite()) {
      throw InputError(m.where + ", " + target_name(i) + ": the transform has non-finite entries");
    }
    for (const auto& [vertex, position] : t.vertex_targets) {
      if (vertex < 0 || vertex >= m.volume.V.rows()) {
        throw InputError(m.where + ", " + target_name(i) + ": vertex target " + std::to_string(vertex) +
                         " is not a vertex of the segment's volume (it has " + std::to_string(m.volume.V.rows()) + ")");
      }
      if (!position.allFinite()) {
        throw InputError(m.where + ", " + target_name(i) + ": the target of vertex " + std::to_string(vertex) +
                         " is not finite");
      }
    }
  }
}

// The prescribed displacements of one segment's tet vertices (sorted by vertex) for its targets.
void prescribed_displacements(const SegmentModel& m, const DeformRequest& request, const std::vector<int>& targets,
                              std::vector<int>& constrained, std::vector<Eigen::Vector3d>& delta) {
  const Eigen::Index nvol = m.volume.V.rows();
  std::vector<int> vertex_owner(static_cast<std::size_t>(nvol), -1);
  std::vector<Eigen::Vector3d> vertex_delta(static_cast<std::size_t>(nvol), Eigen::Vector3d::Zero());
  std::vector<int> face_owner(static_cast<std::size_t>(m.volume.F.rows()), -1);
  for (int ti : targets) {  // request order: later targets win
    const SurfaceTarget& t = request.targets[static_cast<std::size_t>(ti)];
    const bool held = t.role == HandleRole::Untouched;
    for (int f : m.surface_faces[static_cast<std::size_t>(t.surface)]) {
      face_owner[static_cast<std::size_t>(f)] = ti;
      for (int k = 0; k < 3; ++k) {
        const int v = m.volume.F(f, k);
        const Eigen::Vector3d p = m.volume.V.row(v).transpose();
        vertex_owner[static_cast<std::size_t>(v)] = ti;
        vertex_delta[static_cast<std::size_t>(v)] = held ? Eigen::Vector3d::Zero() : Eigen::Vector3d(t.transform * p - p);
      }
    }
    for (const auto& [v, position] : t.vertex_targets) {
      vertex_owner[static_cast<std::size_t>(v)] = ti;
      vertex_delta[static_cast<std::size_t>(v)] = held ? Eigen::Vector3d::Zero()
                                                       : Eigen::Vector3d(position - m.volume.V.row(v).transpose());
    }
  }
  constrained.clear();
  delta.clear();
  for (int v : m.boundary_vertices) {
    if (v < nvol && vertex_owner[static_cast<std::size_t>(v)] >= 0) {
      constrained.push_back(v);
      delta.push_back(vertex_delta[static_cast<std::size_t>(v)]);
      continue;
    }
    // A Steiner point on the boundary: constrained when it lies on a targeted face; its
    // displacement interpolates the face's corners (exact for an affine transform).
    int best_face = -1;
    for (int f : m.mesh.boundary_faces[static_cast<std::size_t>(v)]) {
      if (face_owner[static_cast<std::size_t>(f)] >= 0 &&
          (best_face < 0 || face_owner[static_cast<std::size_t>(f)] > face_owner[static_cast<std::size_t>(best_face)])) {
        best_face = f;
      }
    }
    if (best_face < 0) continue;
    const Eigen::Vector3i F = m.volume.F.row(best_face).transpose();
    const Eigen::Vector3d w = triangle_barycentric(m.mesh.V.row(v).transpose(), m.volume.V.row(F(0)).transpose(),
                                                   m.volume.V.row(F(1)).transpose(), m.volume.V.row(F(2)).transpose());
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) d += w(k) * vertex_delta[static_cast<std::size_t>(F(k))];
    constrained.push_back(v);
    delta.push_back(d);
  }
  // Volume vertices given explicit targets without lying on a targeted surface.
  for (Eigen::Index v = 0; v < nvol; ++v) {
    if (vertex_owner[static_cast<std::size_t>(v)] < 0 || std::binary_search(constrained.begin(), constrained.end(), static_cast<int>(v))) continue;
    const auto at = std::lower_bound(constrained.begin(), constrained.end(), static_cast<int>(v)) - constrained.begin();
    constrained.insert(constrained.begin() + at, static_cast<int>(v));
    delta.insert(delta.begin() + at, vertex_delta[static_cast<std::size_t>(v)]);
  }
}

// Whether the points span at least a plane (three non-collinear ones), which pins the rigid motions.
bool pins_rigid_motions(const TetMesh& m, const std::vector<int>& vertices) {
  if (vertices.size() < 3) return false;
  const Eigen::Vector3d a = m.V.row(vertices.front()).transpose();
  Eigen::Vector3d dir = Eigen::Vector3d::Zero();
  double scale = 0.0;
  for (int v : vertices) scale = std::max(scale, (m.V.row(v).transpose() - a).norm());
  for (int v : vertices) {
    const Eigen::Vector3d d = m.V.row(v).transpose() - a;
    if (dir.isZero()) {
      if (d.norm() > 1e-9 * scale) dir = d.normalized();
    } else if (d.cross(dir).norm() > 1e-9 * scale) {
      return true;
    }
  }
  return false;
}

// The cached factorisation for `constrained`, or a new one (counted in `factorizations`).
Factor& factor_for(SegmentModel& m, const std::vector<int>& constrained, int cache_size, int& factorizations) {
  for (auto it = m.cache.begin(); it != m.cache.end(); ++it) {
    if ((*it)->constrained == constrained) {
      m.cache.splice(m.cache.begin(), m.cache, it);
      return *m.cache.front();
    }
  }
  auto factor = std::make_unique<Factor>();
  factor->constrained = constrained;
  const int n = static_cast<int>(m.mesh.V.rows());
  factor->free_slot.assign(static_cast<std::size_t>(n), -1);
  std::vector<int> constrained_slot(static_cast<std::size_t>(n), -1);
  int free_count = 0;
  for (std::size_t c = 0; c < constrained.size(); ++c) constrained_slot[static_cast<std::size_t>(constrained[c])] = static_cast<int>(c);
  // A vertex in no tetrahedron has no stiffness: it is neither solved for nor moved.
  for (int v = 0; v < n; ++v) {
    if (constrained_slot[static_cast<std::size_t>(v)] < 0 && m.meshed[static_cast<std::size_t>(v)]) {
      factor->free_slot[static_cast<std::size_t>(v)] = free_count++;
    }
  }
  std::vector<Eigen::Triplet<double>> ff, fc;
  for (int col = 0; col < m.K.outerSize(); ++col) {
    const int vc = col / 3, kc = col % 3;
    for (Eigen::SparseMatrix<double>::InnerIterator it(m.K, col); it; ++it) {
      const int vr = static_cast<int>(it.row()) / 3, kr = static_cast<int>(it.row()) % 3;
      const int fr = factor->free_slot[static_cast<std::size_t>(vr)];
      if (fr < 0) continue;
      const int fcol = factor->free_slot[static_cast<std::size_t>(vc)];
      if (fcol >= 0) {
        ff.emplace_back(3 * fr + kr, 3 * fcol + kc, it.value());
      } else {
        fc.emplace_back(3 * fr + kr, 3 * constrained_slot[static_cast<std::size_t>(vc)] + kc, it.value());
      }
    }
  }
  Eigen::SparseMatrix<double> K_ff(3 * free_count, 3 * free_count);
  K_ff.setFromTriplets(ff.begin(), ff.end());
  factor->K_fc.resize(3 * free_count, 3 * static_cast<int>(constrained.size()));
  factor->K_fc.setFromTriplets(fc.begin(), fc.end());
  if (free_count > 0) {
    factor->llt.setMode(Eigen::CholmodAuto);
    factor->llt.compute(K_ff);
    if (factor->llt.info() != Eigen::Success) {
      double worst = std::numeric_limits<double>::infinity();
      for (int t = 0; t < m.mesh.T.rows(); ++t) {
        worst = std::min(worst, shape_quality(m.mesh.V.row(m.mesh.T(t, 0)).transpose(), m.mesh.V.row(m.mesh.T(t, 1)).transpose(),
                                              m.mesh.V.row(m.mesh.T(t, 2)).transpose(), m.mesh.V.row(m.mesh.T(t, 3)).transpose()));
      }
      throw InputError(m.where + ": the sparse Cholesky factorisation of the free stiffness block (" +
                       std::to_string(3 * free_count) + " unknowns) failed: it is not positive definite in floating point "
                       "(the worst tetrahedron's shape quality is " + format_number(worst) + ", 1 = regular; " +
                       std::to_string(m.mesh.dropped_flat_tets) + " flat ones were left out); try another quality_ratio "
                       "or max_tet_volume, or a larger min_vulnerability");
    }
  }
  ++factorizations;
  m.cache.push_front(std::move(factor));
  while (static_cast<int>(m.cache.size()) > cache_size) m.cache.pop_back();
  return *m.cache.front();
}

DeformResult FemSession::deform(const DeformRequest& request, const StageContext& context) {
  const auto start = Clock::now();
  check_request(*this, request);
  std::vector<std::vector<int>> targets_of(models.size());
  for (std::size_t i = 0; i < request.targets.size(); ++i) {
    if (request.targets[i].role == HandleRole::Untouched) continue;  // not a constraint
    targets_of[static_cast<std::size_t>(request.targets[i].segment_index)].push_back(static_cast<int>(i));
  }

  // Per segment: boundary conditions, the cached or new factorisation, the solve (YK14 Eq. 5 with
  // the prescribed vertices eliminated: K_ff δ_f = -K_fc δ_c).
  std::vector<MatrixX3d> deformed(models.size());
  std::vector<int> factorizations(models.size(), 0);
  std::vector<double> residual(models.size(), 0.0);
  std::vector<double> factor_bytes(models.size(), 0.0), triangular_ms(models.size(), 0.0);
  std::vector<int> supernodal(models.size(), 0);
  parallel_for(models.size(), std::max(1, context.threads), [&](std::size_t i) {
    if (targets_of[i].empty()) return;  // rigid in place
    SegmentModel& m = models[i];
    std::vector<int> constrained;
    std::vector<Eigen::Vector3d> delta;
    prescribed_displacements(m, request, targets_of[i], constrained, delta);
    std::vector<std::vector<int>> constrained_in(static_cast<std::size_t>(m.pieces));
    for (int v : constrained) {
      if (m.piece[static_cast<std::size_t>(v)] >= 0) constrained_in[static_cast<std::size_t>(m.piece[static_cast<std::size_t>(v)])].push_back(v);
    }
    for (int p = 0; p < m.pieces; ++p) {
      const std::vector<int>& c = constrained_in[static_cast<std::size_t>(p)];
      if (pins_rigid_motions(m.mesh, c)) continue;
      const std::string which = m.pieces > 1 ? "piece " + std::to_string(p + 1) + " of the " +
                                                   std::to_string(m.pieces) + " separate pieces of the volume"
                                             : "the volume";
      throw InputError(m.where + ": the targets constrain " + std::to_string(c.size()) + " vertices of " + which +
                       ", which do not span a plane, so its rotation is free (its stiffness block is singular); "
                       "target or anchor another surface of the segment");
    }
    Factor& factor = factor_for(m, constrained, options_.factorization_cache, factorizations[i]);
    Eigen::VectorXd dc(3 * static_cast<Eigen::Index>(constrained.size()));
    for (std::size_t c = 0; c < constrained.size(); ++c) dc.segment<3>(3 * static_cast<Eigen::Index>(c)) = delta[c];
    const Eigen::Index free_dofs = factor.K_fc.rows();
    Eigen::VectorXd df;
    if (free_dofs > 0) {
      const Eigen::VectorXd rhs = -(factor.K_fc * dc);
      const auto solve_start = Clock::now();
      df = factor.llt.solve(rhs);
      triangular_ms[i] = 1000.0 * seconds_since(solve_start);
      if (!df.allFinite()) {
        throw InputError(m.where + ": the solve of the free stiffness block gave non-finite displacements "
                         "(the block is singular in floating point); try another quality_ratio or max_tet_volume");
      }
      factor_bytes[i] = factor.llt.factor_bytes();
      supernodal[i] = factor.llt.supernodal() ? 1 : 0;
    }
    MatrixX3d X = m.mesh.V;
    for (int v = 0; v < X.rows(); ++v) {
      const int slot = factor.free_slot[static_cast<std::size_t>(v)];
      if (slot >= 0) X.row(v) += df.segment<3>(3 * slot).transpose();
    }
    for (std::size_t c = 0; c < constrained.size(); ++c) {
      X.row(constrained[c]) += delta[c].transpose();
      residual[i] = std::max(residual[i], (X.row(constrained[c]) - m.mesh.V.row(constrained[c]) - delta[c].transpose()).norm());
    }
    deformed[i] = std::move(X);
  });

  const double solve_ms = 1000.0 * seconds_since(start);
  DeformResult result;
  result.shape_id = shape_id_;
  int solved = 0;
  double bytes = 0.0, triangular = 0.0;
  int supernodal_factors = 0;
  for (std::size_t i = 0; i < models.size(); ++i) {
    bytes += factor_bytes[i];
    triangular += triangular_ms[i];
    supernodal_factors += supernodal[i];
    result.tets += static_cast<int>(models[i].mesh.T.rows());
    result.factorizations += factorizations[i];
    result.handle_residual = std::max(result.handle_residual, residual[i]);
    if (deformed[i].rows() == 0) continue;
    ++solved;
    const TetMesh& m = models[i].mesh;
    const MatrixX3d& X = deformed[i];
    double volume = 0.0;
    for (int t = 0; t < m.T.rows(); ++t) {
      const double v = signed_tet_volume(X.row(m.T(t, 0)).transpose(), X.row(m.T(t, 1)).transpose(),
                                         X.row(m.T(t, 2)).transpose(), X.row(m.T(t, 3)).transpose());
      volume += v;
      if (v <= 0.0) ++result.inverted_tets;
    }
    result.volume_change = std::max(result.volume_change, std::abs(volume - models[i].rest_volume) / models[i].rest_volume);
  }

  // Original vertices by barycentric embedding; the others by ARAP.
  const auto embed_start = Clock::now();
  result.V = original_.V;
  for (std::size_t v = 0; v < embedding.size(); ++v) {
    const Embedding& e = embedding[v];
    if (e.tet < 0 || deformed[static_cast<std::size_t>(e.model)].rows() == 0) continue;
    const MatrixX3d& X = deformed[static_cast<std::size_t>(e.model)];
    const TetMatrix& T = models[static_cast<std::size_t>(e.model)].mesh.T;
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    for (int k = 0; k < 4; ++k) p += e.weights(k) * X.row(T(e.tet, k));
    result.V.row(static_cast<Eigen::Index>(v)) = p;
  }
  const double embed_ms = 1000.0 * seconds_since(embed_start);
  const auto arap_start = Clock::now();
  result.outside_vertices = outside->count();
  if (solved > 0) outside->follow(result.V);
  const double arap_ms = 1000.0 * seconds_since(arap_start);
  // Never hand back non-finite vertices: name the segment (or the ARAP part) that produced one.
  for (Eigen::Index v = 0; v < result.V.rows(); ++v) {
    if (result.V.row(v).allFinite()) continue;
    const Embedding& e = embedding[static_cast<std::size_t>(v)];
    throw InputError(e.tet >= 0 ? models[static_cast<std::size_t>(e.model)].where + ": vertex " + std::to_string(v) +
                                      " of the model came out non-finite from its tetrahedron " + std::to_string(e.tet) +
                                      " (a degenerate tetrahedron?)"
                                : "shape '" + shape_id_ + "': vertex " + std::to_string(v) +
                                      ", outside every volume, came out non-finite from the ARAP that carries it");
  }

  double weighted = 0.0, weights = 0.0;
  // An edge whose two ends did not move adds exactly 0, so only moved ones are evaluated; the
  // weights' sum does not depend on the edit.
  for (std::size_t e = 0; e < salient_edges.size(); ++e) {
    const auto [a, b] = salient_edges[e];
    const double rest = salient_rest[e];
    if (!(rest > 0.0)) continue;
    if (result.V.row(a) == original_.V.row(a) && result.V.row(b) == original_.V.row(b)) continue;
    const double now = (result.V.row(a) - result.V.row(b)).norm();
    weighted += salient_weights[e] * std::abs(now - rest) / rest;
  }
  weights = salient_weight_sum;
  result.salient_distortion = weights > 0.0 ? weighted / weights : 0.0;

  result.converged = true;
  result.iterations = 1;
  result.precompute_seconds = precompute_seconds;
  result.solve_seconds = seconds_since(start);
  result.message = "fem (" + options_.material + "): " + std::to_string(solved) + " of " +
                   std::to_string(models.size()) + " segments solved, " + std::to_string(result.factorizations) +
                   " factorisation(s) computed, " + std::to_string(result.outside_vertices) +
                   " vertices outside every volume; ms: solve " + format_number(solve_ms) + ", embedding " +
                   format_number(embed_ms) + ", arap " + format_number(arap_ms) + "; factor bytes " +
                   std::to_string(static_cast<long long>(bytes)) + " (" + std::to_string(supernodal_factors) + " supernodal), triangular solves ms " +
                   format_number(triangular);
  int flat = 0;
  for (const SegmentModel& m : models) flat += m.mesh.dropped_flat_tets;
  if (flat > 0) result.message += "; " + std::to_string(flat) + " flat tetrahedra left out of TetGen's meshes";
  if (result.inverted_tets > 0) {
    result.message += "; WARNING: " + std::to_string(result.inverted_tets) +
                      " tetrahedra inverted (the edit folds the volume; reduce it)";
  }
  return result;
}

}  // namespace
}  // namespace cohandle::fem

COHANDLE_PLUGIN("fem", "1.0.0", "Volumetric deformation with YK14's vulnerability material on TetGen meshes") {
  const cohandle::fem::FemOptions d;
  cohandle::ParamSchema schema;
  schema.add_enum("material", d.material, {"vulnerability", "homogeneous"},
                  "YK14's anisotropic vulnerability material, or homogeneous isotropic (E = 1, G = 1/2; YK14 Fig. 12)");
  schema.add_double("quality_ratio", d.mesh.quality_ratio, "TetGen -q: largest radius-edge ratio of a tetrahedron",
                    1.2, 100.0);
  schema.add_double("max_tet_volume", d.mesh.max_tet_volume, "TetGen -a: largest tetrahedron volume", 1e-6, 1.0,
                    "fraction of the segment volume");
  schema.add_bool("keep_boundary", d.mesh.keep_boundary, "TetGen -Y: no Steiner points on the volume's triangles");
  schema.add_double("feature_radius", d.feature_radius, "neighbourhood of the vulnerability analysis", 1e-4, 0.5,
                    "fraction of the bbox diagonal");
  schema.add_double("min_vulnerability", d.min_vulnerability,
                    "smallest Young's modulus of the vulnerability material (keeps K positive definite)", 1e-4, 1.0);
  schema.add_double("embed_tolerance", d.embed_tolerance,
                    "vertices this close outside their volume are embedded in the nearest tetrahedron", 0.0, 0.5,
                    "fraction of the bbox diagonal");
  schema.add_int("factorization_cache", d.factorization_cache,
                 "factorisations kept per segment (one per set of constrained vertices)", 1, 64);
  schema.add_int("arap_iterations", d.arap_iterations, "ARAP iterations for vertices outside every volume", 1, 1000);
  registrar.add<cohandle::fem::Fem>(
      "fem",
      "YK14 §5: linear FEM on TetGen meshes of the abstraction volumes with the anisotropic vulnerability "
      "material, cached CHOLMOD factorisations, barycentric embedding and ARAP outside the volumes",
      schema);
}
