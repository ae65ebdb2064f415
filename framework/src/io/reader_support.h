#pragma once
// Internal to the io concept: the per-format readers and what they share.
//
// Each reader builds a MeshBuilder (positions, triangles, one label per triangle or none) and
// hands it to finish_mesh, which applies the checks every format needs (no faces, label count).
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "cohandle/model/mesh.h"

namespace cohandle {
namespace io_internal {

struct MeshBuilder {
  std::vector<std::array<double, 3>> positions;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::string> labels;  ///< one per triangle, or empty
};

/// Whole file as bytes. Throws InputError when `path` is missing, not a regular file or unreadable.
std::string read_file_bytes(const std::string& path);

/// Throws InputError when the builder has no triangles or its label count is wrong; then moves
/// it into a Mesh.
Mesh finish_mesh(MeshBuilder&& builder, const std::string& path);

/// Splits the polygon `corners` (indices into `positions`, at least 3, all valid) into
/// triangles appended to `out`, keeping the polygon's winding. Convex polygons become a fan from
/// the first corner; non-convex ones are ear-clipped in the polygon's best-fit plane (Newell
/// normal). Returns the number of triangles appended (corners.size() - 2).
std::size_t triangulate_polygon(const std::vector<std::array<double, 3>>& positions,
                                const std::vector<int>& corners,
                                std::vector<std::array<int, 3>>& out);

/// Splits `text` into lines without their terminators ("\n", "\r\n"); `lines[i]` is line i + 1.
std::vector<std::string_view> split_lines(std::string_view text);

/// Whitespace-separated tokens of `line` before any '#' comment when `strip_comment` is set.
std::vector<std::string_view> split_tokens(std::string_view line, bool strip_comment);

/// Parses a whole token as a double (strtod syntax, so "nan" and "inf" parse and must be checked
/// by the caller). Returns false when the token is not a number.
bool parse_double(std::string_view token, double* value);

/// Throws InputError naming `path` when `bytes`, the content of a `format` text file, hold NUL
/// bytes (binary data, or UTF-16/32 text), the one fault text parsers would otherwise report as
/// an empty mesh.
void check_text(std::string_view bytes, const std::string& path, const std::string& format);
/// Parses a whole token as a decimal integer (optionally signed). False when it is not one.
bool parse_long(std::string_view token, long long* value);

Mesh read_obj(const std::string& path);
Mesh read_off(const std::string& path);
Mesh read_ply(const std::string& path);
Mesh read_stl(const std::string& path);
/// `binary` selects GLB; otherwise a .gltf JSON file with external or embedded buffers.
Mesh read_gltf(const std::string& path, bool binary);

}  // namespace io_internal
}  // namespace cohandle
