#pragma once
// Meshes as compact JSON for the HTML report: float32 positions and uint32 indices in base64.
#include <cstddef>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"
#include "cohandle/model/mesh.h"

namespace cohandle {

/// Standard base64 (RFC 4648, with '=' padding) of `size` bytes.
COHANDLE_EXPORT std::string base64_encode(const void* data, std::size_t size);

/// Bytes back from standard base64; throws InputError on a character outside the alphabet or a
/// length that is not a multiple of 4.
COHANDLE_EXPORT std::vector<unsigned char> base64_decode(const std::string& text);

/// A vertex clustering of `mesh` that leaves at most `max_faces` faces: vertices are merged per
/// cell of a uniform grid over the bounding box (the finest of 2^k cells along its longest side,
/// k = 10 down to 2, that is small enough), faces whose corners fall into fewer than three
/// cells are dropped. `cluster[v]` is vertex v's merged vertex, `faces` the faces kept (in
/// merged indices). A mesh with no more than `max_faces` faces is kept as it is (identity map).
struct VertexClustering {
  std::vector<int> cluster;  ///< per original vertex, its merged vertex
  int merged = 0;            ///< merged vertices
  MatrixX3i faces;           ///< kept faces, merged indices
  std::vector<int> kept;     ///< per kept face its original face index
  bool decimated = false;
};
COHANDLE_EXPORT VertexClustering cluster_vertices(const Mesh& mesh, std::size_t max_faces);

/// The mesh as { vertices, faces, positions (base64 float32 x,y,z per vertex), indices (base64
/// uint32, three per face), labels (distinct face labels, in order of first use), face_labels
/// (base64 uint32 index into labels per face; only when the mesh has labels) }, through
/// `clustering` (from cluster_vertices on this mesh or on one with the same vertex count and
/// faces, such as the model before a deformation): a merged vertex is the mean of its vertices.
/// Throws InputError when the clustering was made for a mesh of another vertex count.
COHANDLE_EXPORT nlohmann::json mesh_payload(const Mesh& mesh, const VertexClustering& clustering);

}  // namespace cohandle
