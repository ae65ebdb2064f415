// OBJ through tinyobjloader, with our own line scan on top: tinyobjloader drops faces with fewer
// than three corners, reads "nan" as 0 and reports out-of-range indices only with the last line
// number, so the scan supplies the line of every `v` and `f` record for exact messages. The
// scan's positions are used too: tinyobjloader's number parser is not correctly rounded (0.3
// reads as 0.30000000000000004), which would break exact write/read round trips.
#include <charconv>
#include <cmath>
#include <limits>
#include <regex>
#include <sstream>

#include <tiny_obj_loader.h>

#include "cohandle/error.h"
#include "reader_support.h"

namespace cohandle {
namespace io_internal {

namespace {

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

// tinyobjloader's error strings carry "line N" for the records it rejects.
int line_in_message(const std::string& message) {
  static const std::regex pattern(R"(line:? (\d+))");
  std::smatch match;
  if (std::regex_search(message, match, pattern)) return std::stoi(match[1].str());
  return 0;
}

struct LineScan {
  std::vector<int> face_lines;  ///< 1-based line of each `f` record, in file order
  std::vector<std::array<double, 3>> positions;  ///< from `v` records, correctly rounded
};

LineScan scan_lines(std::string_view text, const std::string& path) {
  LineScan scan;
  const std::vector<std::string_view> lines = split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int line = static_cast<int>(i + 1);
    const std::vector<std::string_view> tokens = split_tokens(lines[i], true);
    if (tokens.empty()) continue;
    if (tokens[0] == "v") {
      if (tokens.size() < 4) {
        throw InputError("vertex has " + std::to_string(tokens.size() - 1) +
                             " coordinates, expected 3 (x y z, optionally followed by r g b)",
                         {path, line});
      }
      std::array<double, 3> p{};
      for (int c = 1; c <= 3; ++c) {
        double& value = p[c - 1];
        if (!parse_double(tokens[c], &value)) {
          throw InputError("vertex coordinate '" + std::string(tokens[c]) + "' is not a number", {path, line});
        }
        if (!std::isfinite(value)) {
          throw InputError("vertex coordinate is " + std::string(tokens[c]) +
                               " (NaN or infinite); fix or remove the vertex in the modelling tool",
                           {path, line});
        }
      }
      scan.positions.push_back(p);
    } else if (tokens[0] == "f") {
      if (tokens.size() < 4) {
        throw InputError("face has " + std::to_string(tokens.size() - 1) +
                             " vertices; a face needs at least 3 (remove the degenerate face)",
                         {path, line});
      }
      for (std::size_t k = 1; k < tokens.size(); ++k) {
        // "v", "v/vt", "v//vn", "v/vt/vn": the vertex number is the part before the first '/'.
        const std::string_view corner = tokens[k].substr(0, tokens[k].find('/'));
        long long index = 0;
        const char* end = corner.data() + corner.size();
        const auto [ptr, ec] = std::from_chars(corner.data() + (corner.size() > 0 && corner[0] == '+' ? 1 : 0), end, index);
        if (ec == std::errc() && ptr == end && index == 0) {
          throw InputError("face corner '" + std::string(tokens[k]) +
                               "': OBJ vertex numbers start at 1 (or count back from -1); 0 names no vertex",
                           {path, line});
        }
        if (ec != std::errc() || ptr != end || index > std::numeric_limits<int>::max() ||
            index < -static_cast<long long>(std::numeric_limits<int>::max())) {
          throw InputError("face corner '" + std::string(tokens[k]) +
                               "' does not start with a vertex number (1-based, or negative to count back; at most " +
                               std::to_string(std::numeric_limits<int>::max()) + ")",
                           {path, line});
        }
      }
      scan.face_lines.push_back(line);
    }
  }
  return scan;
}

}  // namespace

Mesh read_obj(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  check_text(bytes, path, "OBJ");
  LineScan scan = scan_lines(bytes, path);

  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
  std::string warn;
  std::string err;
  std::istringstream stream(bytes);
  // No material reader: mtllib/usemtl only affect appearance, and a missing .mtl must not fail.
  const bool ok = tinyobj::LoadObj(&attrib, &shapes, &materials, &warn, &err, &stream,
                                   /*readMatFn=*/nullptr, /*triangulate=*/false,
                                   /*default_vcols_fallback=*/false);
  if (!ok) {
    const std::string message = trim(err.empty() ? warn : err);
    throw InputError("cannot parse OBJ: " + (message.empty() ? std::string("unknown error") : message),
                     {path, line_in_message(message)});
  }
  const std::size_t vertex_count = attrib.vertices.size() / 3;
  std::size_t face_count = 0;
  for (const tinyobj::shape_t& shape : shapes) face_count += shape.mesh.num_face_vertices.size();
  if (vertex_count != scan.positions.size() || face_count != scan.face_lines.size()) {
    throw InputError("cannot parse OBJ: the file has " + std::to_string(scan.positions.size()) + " vertex and " +
                         std::to_string(scan.face_lines.size()) + " face records but " +
                         std::to_string(vertex_count) + " vertices and " + std::to_string(face_count) +
                         " faces were read; check the file for malformed records",
                     {path});
  }

  MeshBuilder builder;
  builder.positions = std::move(scan.positions);
  bool any_group = false;
  std::size_t face = 0;
  std::vector<int> corners;
  for (const tinyobj::shape_t& shape : shapes) {
    const std::string name = trim(shape.name);
    any_group = any_group || !name.empty();
    std::size_t offset = 0;
    for (const unsigned int arity : shape.mesh.num_face_vertices) {
      const int line = scan.face_lines[face];
      corners.clear();
      for (unsigned int k = 0; k < arity; ++k) {
        const int index = shape.mesh.indices[offset + k].vertex_index;
        if (index < 0) {
          throw InputError("face has a relative (negative) index reaching before the first vertex; "
                               "only " + std::to_string(vertex_count) + " vertices exist",
                           {path, line});
        }
        if (static_cast<std::size_t>(index) >= vertex_count) {
          throw InputError("face refers to vertex " + std::to_string(index + 1) + " but the file has " +
                               std::to_string(vertex_count) + " vertices (indices are 1-based)",
                           {path, line});
        }
        corners.push_back(index);
      }
      offset += arity;
      const std::size_t added = triangulate_polygon(builder.positions, corners, builder.triangles);
      builder.labels.insert(builder.labels.end(), added, name);
      ++face;
    }
  }
  if (!any_group) {
    builder.labels.clear();
  } else {
    for (std::string& label : builder.labels) {
      if (label.empty()) label = "default";
    }
  }
  return finish_mesh(std::move(builder), path);
}

}  // namespace io_internal
}  // namespace cohandle
