#pragma once
// Reading and writing meshes.
//
// Readers return triangle meshes (polygons are triangulated) with per-face part labels where
// the format carries them: OBJ groups (`g`) and objects (`o`), glTF node names. Every problem
// with a file (missing, truncated, index out of range, NaN or infinite coordinate, empty mesh,
// label count that does not match the face count) is an InputError naming the file and, where
// the format has lines, the line.
#include <optional>
#include <string>
#include <vector>

#include "cohandle/model/mesh.h"

namespace cohandle {

enum class MeshFormat { Obj, Off, Ply, Stl, Gltf, Glb };

/// From the file extension (case-insensitive); std::nullopt when it is not a mesh format.
COHANDLE_EXPORT std::optional<MeshFormat> mesh_format_from_path(const std::string& path);

/// Reads any supported format, chosen by extension. Throws InputError.
COHANDLE_EXPORT Mesh read_mesh(const std::string& path);

/// Reads a `.labels` side file: one label per line, in face order. Blank lines and lines
/// starting with '#' are skipped. Throws InputError when the count differs from `face_count`.
COHANDLE_EXPORT std::vector<std::string> read_labels(const std::string& path, std::size_t face_count);

/// Writes an OBJ; consecutive faces with the same label form a `g` group. Throws InputError
/// when the file cannot be written.
COHANDLE_EXPORT void write_obj(const std::string& path, const Mesh& mesh);
/// Writes a binary PLY (labels as a per-face `label` index property plus a comment table).
COHANDLE_EXPORT void write_ply(const std::string& path, const Mesh& mesh);
/// Writes a GLB with one node per label (node name = label).
COHANDLE_EXPORT void write_glb(const std::string& path, const Mesh& mesh);
/// Writes any supported output format (obj, ply, glb), chosen by extension.
COHANDLE_EXPORT void write_mesh(const std::string& path, const Mesh& mesh);

}  // namespace cohandle
