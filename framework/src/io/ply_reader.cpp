// PLY (ascii, binary little and big endian), parsed here rather than with CGAL: CGAL 5.5's
// polygon-soup reader reports problems only as `false` and drops the per-face `label` property
// and the `comment label` table our writer stores. ASCII records are one per line (as the format
// lays them out), so problems are reported by line; binary ones by element index.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>

#include "cohandle/error.h"
#include "reader_support.h"

namespace cohandle {
namespace io_internal {

namespace {

enum class Encoding { Ascii, BinaryLittle, BinaryBig };
enum class Scalar { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

struct Property {
  std::string name;
  bool is_list = false;
  Scalar count_type = Scalar::UInt8;  ///< for lists
  Scalar value_type = Scalar::Float32;
};

struct Element {
  std::string name;
  long long count = 0;
  int header_line = 0;
  std::vector<Property> properties;
};

struct Header {
  Encoding encoding = Encoding::Ascii;
  std::vector<Element> elements;
  std::map<long long, std::string> label_names;
  std::size_t data_offset = 0;  ///< first byte after end_header's line
  int data_line = 0;            ///< 1-based line of the first ascii record
};

bool scalar_from_name(std::string_view name, Scalar* type) {
  static const std::pair<const char*, Scalar> names[] = {
      {"char", Scalar::Int8},     {"int8", Scalar::Int8},       {"uchar", Scalar::UInt8},
      {"uint8", Scalar::UInt8},   {"short", Scalar::Int16},     {"int16", Scalar::Int16},
      {"ushort", Scalar::UInt16}, {"uint16", Scalar::UInt16},   {"int", Scalar::Int32},
      {"int32", Scalar::Int32},   {"uint", Scalar::UInt32},     {"uint32", Scalar::UInt32},
      {"float", Scalar::Float32}, {"float32", Scalar::Float32}, {"double", Scalar::Float64},
      {"float64", Scalar::Float64}};
  for (const auto& entry : names) {
    if (name == entry.first) {
      *type = entry.second;
      return true;
    }
  }
  return false;
}

std::size_t scalar_size(Scalar type) {
  switch (type) {
    case Scalar::Int8:
    case Scalar::UInt8: return 1;
    case Scalar::Int16:
    case Scalar::UInt16: return 2;
    case Scalar::Int32:
    case Scalar::UInt32:
    case Scalar::Float32: return 4;
    case Scalar::Float64: return 8;
  }
  return 0;
}

Header parse_header(const std::string& bytes, const std::string& path) {
  Header header;
  std::size_t pos = 0;
  int line = 0;
  bool saw_format = false;
  while (true) {
    if (pos >= bytes.size()) {
      throw InputError("PLY header has no 'end_header' line (truncated or not a PLY file)", {path, line});
    }
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string_view text(bytes.data() + pos, end - pos);
    if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
    pos = end + 1;
    ++line;
    const std::vector<std::string_view> tokens = split_tokens(text, false);
    if (line == 1) {
      if (tokens.size() != 1 || tokens[0] != "ply") {
        throw InputError("not a PLY file: the first line must be 'ply'", {path, 1});
      }
      continue;
    }
    if (tokens.empty()) continue;
    const std::string_view key = tokens[0];
    if (key == "end_header") break;
    if (key == "format") {
      if (tokens.size() < 2) throw InputError("PLY 'format' line names no format", {path, line});
      if (tokens[1] == "ascii") {
        header.encoding = Encoding::Ascii;
      } else if (tokens[1] == "binary_little_endian") {
        header.encoding = Encoding::BinaryLittle;
      } else if (tokens[1] == "binary_big_endian") {
        header.encoding = Encoding::BinaryBig;
      } else {
        throw InputError("unknown PLY format '" + std::string(tokens[1]) +
                             "' (expected ascii, binary_little_endian or binary_big_endian)",
                         {path, line});
      }
      saw_format = true;
    } else if (key == "comment") {
      // Label table written by write_ply: "comment label <index> <name with spaces>".
      long long index = 0;
      if (tokens.size() >= 4 && tokens[1] == "label" && parse_long(tokens[2], &index)) {
        const std::size_t name_start = static_cast<std::size_t>(tokens[3].data() - text.data());
        std::string name(text.substr(name_start));
        while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
        header.label_names[index] = name;
      }
    } else if (key == "obj_info") {
      continue;
    } else if (key == "element") {
      long long count = 0;
      if (tokens.size() != 3 || !parse_long(tokens[2], &count) || count < 0) {
        throw InputError("PLY 'element' line must be 'element <name> <count>'", {path, line});
      }
      header.elements.push_back({std::string(tokens[1]), count, line, {}});
    } else if (key == "property") {
      if (header.elements.empty()) throw InputError("PLY 'property' line before any 'element'", {path, line});
      Property property;
      bool ok = false;
      if (tokens.size() == 5 && tokens[1] == "list") {
        property.is_list = true;
        property.name = std::string(tokens[4]);
        ok = scalar_from_name(tokens[2], &property.count_type) && scalar_from_name(tokens[3], &property.value_type);
      } else if (tokens.size() == 3) {
        property.name = std::string(tokens[2]);
        ok = scalar_from_name(tokens[1], &property.value_type);
      }
      if (!ok) {
        throw InputError("PLY 'property' line must be 'property <type> <name>' or "
                         "'property list <count type> <value type> <name>' with types such as uchar, int, float",
                         {path, line});
      }
      header.elements.back().properties.push_back(property);
    } else {
      throw InputError("unknown PLY header keyword '" + std::string(key) + "'", {path, line});
    }
  }
  if (!saw_format) throw InputError("PLY header has no 'format' line", {path, line});
  header.data_offset = pos;
  header.data_line = line + 1;
  return header;
}

// Where each element's interesting properties are; -1 when absent.
struct Layout {
  int x = -1, y = -1, z = -1;
  int corners = -1;
  int label = -1;
};

Layout find_layout(const Element& element) {
  Layout layout;
  for (std::size_t i = 0; i < element.properties.size(); ++i) {
    const Property& p = element.properties[i];
    const int at = static_cast<int>(i);
    if (!p.is_list && p.name == "x") layout.x = at;
    if (!p.is_list && p.name == "y") layout.y = at;
    if (!p.is_list && p.name == "z") layout.z = at;
    if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) layout.corners = at;
    if (!p.is_list && p.name == "label") layout.label = at;
  }
  return layout;
}

// One element record's values: scalars as doubles, the corner list as integers. Only the
// properties we use are kept; the rest is still consumed so the next record starts right.
struct RecordValues {
  std::vector<double> scalars;  ///< indexed like the element's properties (0 for lists)
  std::vector<long long> list;  ///< the values of the corner list, if any
};

class BinaryCursor {
 public:
  BinaryCursor(const std::string& bytes, std::size_t offset, bool big_endian)
      : bytes_(bytes), pos_(offset), big_endian_(big_endian) {}

  bool read(Scalar type, double* value) {
    const std::size_t size = scalar_size(type);
    if (pos_ + size > bytes_.size()) return false;
    unsigned char raw[8];
    std::memcpy(raw, bytes_.data() + pos_, size);
    pos_ += size;
    if (big_endian_ != host_is_big_endian()) {
      for (std::size_t i = 0; i < size / 2; ++i) std::swap(raw[i], raw[size - 1 - i]);
    }
    switch (type) {
      case Scalar::Int8: *value = static_cast<std::int8_t>(raw[0]); break;
      case Scalar::UInt8: *value = raw[0]; break;
      case Scalar::Int16: *value = load<std::int16_t>(raw); break;
      case Scalar::UInt16: *value = load<std::uint16_t>(raw); break;
      case Scalar::Int32: *value = load<std::int32_t>(raw); break;
      case Scalar::UInt32: *value = load<std::uint32_t>(raw); break;
      case Scalar::Float32: *value = load<float>(raw); break;
      case Scalar::Float64: *value = load<double>(raw); break;
    }
    return true;
  }
  std::size_t position() const { return pos_; }

 private:
  template <typename T>
  static T load(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof(T));
    return value;
  }
  static bool host_is_big_endian() {
    const std::uint16_t probe = 1;
    unsigned char first;
    std::memcpy(&first, &probe, 1);
    return first == 0;
  }

  const std::string& bytes_;
  std::size_t pos_;
  bool big_endian_;
};

bool is_integer_type(Scalar type) { return type != Scalar::Float32 && type != Scalar::Float64; }

}  // namespace

Mesh read_ply(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  const Header header = parse_header(bytes, path);
  const bool ascii = header.encoding == Encoding::Ascii;

  const Element* vertex_element = nullptr;
  const Element* face_element = nullptr;
  for (const Element& element : header.elements) {
    if (element.name == "vertex" && vertex_element == nullptr) vertex_element = &element;
    if (element.name == "face" && face_element == nullptr) face_element = &element;
  }
  if (vertex_element == nullptr) throw InputError("PLY file has no 'vertex' element", {path});
  const Layout vertex_layout = find_layout(*vertex_element);
  if (vertex_layout.x < 0 || vertex_layout.y < 0 || vertex_layout.z < 0) {
    throw InputError("PLY 'vertex' element lacks an x, y or z property", {path, vertex_element->header_line});
  }
  Layout face_layout;
  if (face_element != nullptr) {
    face_layout = find_layout(*face_element);
    if (face_layout.corners < 0) {
      throw InputError("PLY 'face' element has no 'vertex_indices' list property", {path, face_element->header_line});
    }
    if (!is_integer_type(face_element->properties[face_layout.corners].value_type)) {
      throw InputError("PLY face property 'vertex_indices' must list integers", {path, face_element->header_line});
    }
    if (face_layout.label >= 0 && !is_integer_type(face_element->properties[face_layout.label].value_type)) {
      throw InputError("PLY face property 'label' must have an integer type", {path, face_element->header_line});
    }
  }
  const long long nv = vertex_element->count;

  // ASCII: one record per non-blank line.
  std::vector<std::string_view> lines;
  std::size_t next_line = 0;
  if (ascii) lines = split_lines(std::string_view(bytes).substr(header.data_offset));
  BinaryCursor cursor(bytes, header.data_offset, header.encoding == Encoding::BinaryBig);

  MeshBuilder builder;
  // A corrupt count must not drive the allocation; every record takes at least one byte.
  builder.positions.reserve(std::min(static_cast<std::size_t>(nv), bytes.size()));
  const bool labelled = face_layout.label >= 0;
  std::vector<int> corners;
  RecordValues values;

  for (const Element& element : header.elements) {
    const bool is_vertex = &element == vertex_element;
    const bool is_face = &element == face_element;
    for (long long r = 0; r < element.count; ++r) {
      int line = 0;
      values.scalars.assign(element.properties.size(), 0.0);
      values.list.clear();
      // Built only for a message: constructing it per record would dominate large binary files.
      auto what_text = [&] { return element.name + " " + std::to_string(r); };
      if (ascii) {
        while (next_line < lines.size() &&
               lines[next_line].find_first_not_of(" \t\r") == std::string_view::npos) {
          ++next_line;
        }
        if (next_line >= lines.size()) {
          throw InputError("the file ends after " + std::to_string(r) + " of the " + std::to_string(element.count) +
                               " '" + element.name +
                               "' records the header declares (truncated file? re-export it)",
                           {path, element.header_line});
        }
        line = header.data_line + static_cast<int>(next_line);
        const std::vector<std::string_view> tokens = split_tokens(lines[next_line], false);
        ++next_line;
        std::size_t t = 0;
        auto take = [&](double* value) {
          if (t >= tokens.size()) {
            throw InputError(what_text() + " has too few values for the properties the header declares", {path, line});
          }
          if (!parse_double(tokens[t], value)) {
            throw InputError(what_text() + ": value '" + std::string(tokens[t]) + "' is not a number", {path, line});
          }
          ++t;
        };
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const Property& property = element.properties[p];
          double value = 0;
          take(&value);
          if (!property.is_list) {
            values.scalars[p] = value;
            continue;
          }
          if (value < 0 || value != std::floor(value)) {
            throw InputError(what_text() + ": list length '" + std::string(tokens[t - 1]) + "' is not a count", {path, line});
          }
          const long long n = static_cast<long long>(value);
          for (long long k = 0; k < n; ++k) {
            take(&value);
            if (is_face && static_cast<int>(p) == face_layout.corners) values.list.push_back(static_cast<long long>(value));
          }
        }
        if (t != tokens.size()) {
          throw InputError(what_text() + " has " + std::to_string(tokens.size()) +
                               " values, more than the properties the header declares",
                           {path, line});
        }
      } else {
        for (std::size_t p = 0; p < element.properties.size(); ++p) {
          const Property& property = element.properties[p];
          double value = 0;
          bool ok = cursor.read(property.is_list ? property.count_type : property.value_type, &value);
          if (ok && property.is_list) {
            const long long n = static_cast<long long>(value);
            for (long long k = 0; k < n && ok; ++k) {
              ok = cursor.read(property.value_type, &value);
              if (ok && is_face && static_cast<int>(p) == face_layout.corners) values.list.push_back(static_cast<long long>(value));
            }
          } else if (ok) {
            values.scalars[p] = value;
          }
          if (!ok) {
            throw InputError("the file ends inside " + what_text() + " of the " + std::to_string(element.count) +
                                 " '" + element.name + "' records the header declares (truncated file? re-export it)",
                             {path});
          }
        }
      }

      if (is_vertex) {
        const std::array<double, 3> p{values.scalars[vertex_layout.x], values.scalars[vertex_layout.y],
                                      values.scalars[vertex_layout.z]};
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
          throw InputError(what_text() + " has a NaN or infinite coordinate; fix the vertex", {path, line});
        }
        builder.positions.push_back(p);
      } else if (is_face) {
        if (values.list.size() < 3) {
          throw InputError(what_text() + " has " + std::to_string(values.list.size()) +
                               " vertices; a face needs at least 3 (remove the degenerate face)",
                           {path, line});
        }
        corners.clear();
        for (const long long index : values.list) {
          if (index < 0 || index >= nv) {
            throw InputError(what_text() + " refers to vertex " + std::to_string(index) + " but the file has " +
                                 std::to_string(nv) + " vertices (indices are 0-based)",
                             {path, line});
          }
          corners.push_back(static_cast<int>(index));
        }
        if (builder.positions.size() != static_cast<std::size_t>(nv)) {
          throw InputError("PLY 'face' element comes before the 'vertex' element; write vertices first",
                           {path, face_element->header_line});
        }
        const std::size_t added = triangulate_polygon(builder.positions, corners, builder.triangles);
        if (labelled) {
          const long long id = static_cast<long long>(values.scalars[face_layout.label]);
          const auto named = header.label_names.find(id);
          builder.labels.insert(builder.labels.end(), added,
                                named != header.label_names.end() ? named->second : std::to_string(id));
        }
      }
    }
  }
  return finish_mesh(std::move(builder), path);
}

}  // namespace io_internal
}  // namespace cohandle
