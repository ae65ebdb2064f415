// STL (ascii and binary), parsed here rather than with CGAL: CGAL 5.5's reader reports problems
// only as `false`, without the line or triangle. STL stores every triangle with its own three
// corners; corners with exactly equal coordinates are merged so the result is an indexed mesh.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "cohandle/error.h"
#include "reader_support.h"

namespace cohandle {
namespace io_internal {

namespace {

struct CornerHash {
  std::size_t operator()(const std::array<double, 3>& p) const {
    std::size_t h = 0;
    for (const double c : p) {
      std::uint64_t bits;
      std::memcpy(&bits, &c, sizeof bits);
      h ^= std::hash<std::uint64_t>()(bits) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    }
    return h;
  }
};

class CornerMerger {
 public:
  explicit CornerMerger(MeshBuilder& builder) : builder_(builder) {}
  int add(std::array<double, 3> p) {
    for (double& c : p) c += 0.0;  // -0 and +0 are the same point
    const auto found = index_.emplace(p, static_cast<int>(builder_.positions.size()));
    if (found.second) builder_.positions.push_back(p);
    return found.first->second;
  }

 private:
  MeshBuilder& builder_;
  std::unordered_map<std::array<double, 3>, int, CornerHash> index_;
};

constexpr std::size_t kBinaryHeader = 84;
constexpr std::size_t kBinaryTriangle = 50;

std::uint32_t load_u32_le(const char* raw) {
  const auto* b = reinterpret_cast<const unsigned char*>(raw);
  return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
         (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
}

float load_f32_le(const char* raw) {
  const std::uint32_t bits = load_u32_le(raw);
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

bool looks_ascii(const std::string& bytes) {
  const std::size_t first = bytes.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || bytes.compare(first, 5, "solid") != 0) return false;
  // Some binary exporters also start their 80-byte header with "solid"; a size that matches the
  // binary triangle count settles it.
  if (bytes.size() >= kBinaryHeader &&
      bytes.size() == kBinaryHeader + kBinaryTriangle * std::uint64_t{load_u32_le(bytes.data() + 80)}) {
    return false;
  }
  return true;
}

Mesh read_binary(const std::string& bytes, const std::string& path) {
  if (bytes.size() < kBinaryHeader) {
    throw InputError("binary STL is " + std::to_string(bytes.size()) +
                         " bytes, shorter than its 84-byte header (truncated file? re-export it)",
                     {path});
  }
  const std::uint64_t n = load_u32_le(bytes.data() + 80);
  const std::uint64_t expected = kBinaryHeader + kBinaryTriangle * n;
  if (bytes.size() < expected) {
    throw InputError("binary STL declares " + std::to_string(n) + " triangles (" + std::to_string(expected) +
                         " bytes) but the file has " + std::to_string(bytes.size()) +
                         " bytes (truncated file? re-export it)",
                     {path});
  }
  MeshBuilder builder;
  CornerMerger merger(builder);
  builder.triangles.reserve(n);
  for (std::uint64_t t = 0; t < n; ++t) {
    // 12 bytes of normal (ignored: recomputed from the winding where needed), 3 corners, 2 attribute bytes.
    const char* record = bytes.data() + kBinaryHeader + kBinaryTriangle * t + 12;
    std::array<int, 3> triangle{};
    for (int c = 0; c < 3; ++c) {
      std::array<double, 3> p{};
      for (int k = 0; k < 3; ++k) p[k] = load_f32_le(record + 12 * c + 4 * k);
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
        throw InputError("triangle " + std::to_string(t) + " corner " + std::to_string(c) +
                             " has a NaN or infinite coordinate; fix the model",
                         {path});
      }
      triangle[c] = merger.add(p);
    }
    builder.triangles.push_back(triangle);
  }
  return finish_mesh(std::move(builder), path);
}

Mesh read_ascii(const std::string& bytes, const std::string& path) {
  const std::vector<std::string_view> lines = split_lines(bytes);
  MeshBuilder builder;
  CornerMerger merger(builder);
  std::vector<int> loop;
  int facet_line = 0;
  bool in_solid = false;
  bool in_facet = false;
  bool in_loop = false;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int line = static_cast<int>(i + 1);
    const std::vector<std::string_view> tokens = split_tokens(lines[i], false);
    if (tokens.empty()) continue;
    const std::string_view key = tokens[0];
    auto expect = [&](bool ok, const char* wanted) {
      if (!ok) {
        throw InputError("expected " + std::string(wanted) + " but found '" + std::string(key) + "'", {path, line});
      }
    };
    if (key == "solid") {
      expect(!in_solid, "'endsolid' before a new 'solid'");
      in_solid = true;
    } else if (key == "endsolid") {
      expect(in_solid && !in_facet, "'endfacet'");
      in_solid = false;
    } else if (key == "facet") {
      expect(in_solid && !in_facet, in_solid ? "'endfacet'" : "'solid'");
      in_facet = true;
      facet_line = line;
    } else if (key == "outer") {
      expect(in_facet && !in_loop, "'facet normal' before 'outer loop'");
      in_loop = true;
      loop.clear();
    } else if (key == "vertex") {
      expect(in_loop, "'outer loop' before 'vertex'");
      if (tokens.size() != 4) throw InputError("'vertex' needs 3 coordinates", {path, line});
      std::array<double, 3> p{};
      for (int c = 0; c < 3; ++c) {
        if (!parse_double(tokens[c + 1], &p[c])) {
          throw InputError("vertex coordinate '" + std::string(tokens[c + 1]) + "' is not a number", {path, line});
        }
        if (!std::isfinite(p[c])) {
          throw InputError("vertex coordinate is " + std::string(tokens[c + 1]) +
                               " (NaN or infinite); fix the model",
                           {path, line});
        }
      }
      loop.push_back(merger.add(p));
    } else if (key == "endloop") {
      expect(in_loop, "'outer loop' before 'endloop'");
      in_loop = false;
      if (loop.size() != 3) {
        throw InputError("facet has " + std::to_string(loop.size()) + " vertices; STL facets need exactly 3",
                         {path, facet_line});
      }
      builder.triangles.push_back({loop[0], loop[1], loop[2]});
    } else if (key == "endfacet") {
      expect(in_facet && !in_loop, "'endloop'");
      in_facet = false;
    } else {
      expect(false, "an STL keyword (solid, facet, outer loop, vertex, endloop, endfacet, endsolid)");
    }
  }
  if (in_facet || in_solid) {
    throw InputError("the file ends inside a " + std::string(in_facet ? "facet" : "solid") +
                         " (truncated file? re-export it)",
                     {path, static_cast<int>(lines.size())});
  }
  return finish_mesh(std::move(builder), path);
}

}  // namespace

Mesh read_stl(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  return looks_ascii(bytes) ? read_ascii(bytes, path) : read_binary(bytes, path);
}

}  // namespace io_internal
}  // namespace cohandle
