// OFF, parsed here rather than with CGAL: CGAL 5.5's polygon-soup reader reports problems only
// as `false` (details on std::cerr), so it cannot name the offending line. Records are read one
// per line, which is how OFF writers lay them out; '#' starts a comment.
#include <cmath>

#include "cohandle/error.h"
#include "reader_support.h"

namespace cohandle {
namespace io_internal {

namespace {

struct Record {
  int line;
  std::vector<std::string_view> tokens;
};

bool is_off_keyword(std::string_view token) {
  // OFF with optional ST (texture), C (colour) and N (normal) prefixes, in that order.
  std::string_view rest = token;
  if (rest.substr(0, 2) == "ST") rest.remove_prefix(2);
  if (rest.substr(0, 1) == "C") rest.remove_prefix(1);
  if (rest.substr(0, 1) == "N") rest.remove_prefix(1);
  return rest == "OFF";
}

long long count_field(const Record& record, std::size_t at, const char* what, const std::string& path) {
  long long value = 0;
  if (at >= record.tokens.size() || !parse_long(record.tokens[at], &value) || value < 0) {
    throw InputError(std::string("OFF header: expected the ") + what +
                         " count (the header is 'OFF' then 'vertices faces edges')",
                     {path, record.line});
  }
  return value;
}

}  // namespace

Mesh read_off(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  check_text(bytes, path, "OFF");
  const std::vector<std::string_view> lines = split_lines(bytes);
  std::vector<Record> records;
  records.reserve(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::vector<std::string_view> tokens = split_tokens(lines[i], true);
    if (!tokens.empty()) records.push_back({static_cast<int>(i + 1), std::move(tokens)});
  }
  if (records.empty() || !is_off_keyword(records[0].tokens[0])) {
    throw InputError("not an OFF file: the first line must be 'OFF' (or COFF, NOFF, STOFF...)",
                     {path, records.empty() ? 1 : records[0].line});
  }
  std::size_t next = 0;
  Record header = records[0];
  header.tokens.erase(header.tokens.begin());
  if (!header.tokens.empty() && header.tokens[0] == "BINARY") {
    throw InputError("binary OFF is not supported; convert the file to ASCII OFF or PLY", {path, header.line});
  }
  if (header.tokens.empty()) {
    if (records.size() < 2) throw InputError("OFF header has no vertex and face counts", {path, records[0].line});
    header = records[1];
    next = 2;
  } else {
    next = 1;
  }
  const long long nv = count_field(header, 0, "vertex", path);
  const long long nf = count_field(header, 1, "face", path);
  if (nv > static_cast<long long>(records.size()) || nf > static_cast<long long>(records.size())) {
    // Counts beyond the number of records can only mean a truncated file; say so before allocating.
    throw InputError("the header declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                         " faces but the file has only " + std::to_string(records.size()) +
                         " records (truncated file? re-export it)",
                     {path, header.line});
  }

  MeshBuilder builder;
  builder.positions.reserve(static_cast<std::size_t>(nv));
  for (long long v = 0; v < nv; ++v, ++next) {
    if (next >= records.size()) {
      throw InputError("the file ends after " + std::to_string(v) + " of the " + std::to_string(nv) +
                           " vertices the header declares (truncated file? re-export it)",
                       {path, header.line});
    }
    const Record& record = records[next];
    if (record.tokens.size() < 3) {
      throw InputError("vertex " + std::to_string(v) + " has " + std::to_string(record.tokens.size()) +
                           " values, expected x y z",
                       {path, record.line});
    }
    std::array<double, 3> p{};
    for (int c = 0; c < 3; ++c) {
      if (!parse_double(record.tokens[c], &p[c])) {
        throw InputError("vertex coordinate '" + std::string(record.tokens[c]) + "' is not a number",
                         {path, record.line});
      }
      if (!std::isfinite(p[c])) {
        throw InputError("vertex " + std::to_string(v) + " has a NaN or infinite coordinate; fix the vertex",
                         {path, record.line});
      }
    }
    builder.positions.push_back(p);
  }

  std::vector<int> corners;
  for (long long f = 0; f < nf; ++f, ++next) {
    if (next >= records.size()) {
      throw InputError("the file ends after " + std::to_string(f) + " of the " + std::to_string(nf) +
                           " faces the header declares (truncated file? re-export it)",
                       {path, header.line});
    }
    const Record& record = records[next];
    long long arity = 0;
    if (!parse_long(record.tokens[0], &arity) || arity < 0) {
      throw InputError("face " + std::to_string(f) + " must start with its vertex count", {path, record.line});
    }
    if (arity < 3) {
      throw InputError("face " + std::to_string(f) + " has " + std::to_string(arity) +
                           " vertices; a face needs at least 3 (remove the degenerate face)",
                       {path, record.line});
    }
    if (static_cast<long long>(record.tokens.size()) < arity + 1) {
      throw InputError("face " + std::to_string(f) + " declares " + std::to_string(arity) + " vertices but lists " +
                           std::to_string(record.tokens.size() - 1),
                       {path, record.line});
    }
    corners.clear();
    for (long long k = 1; k <= arity; ++k) {
      long long index = 0;
      if (!parse_long(record.tokens[k], &index)) {
        throw InputError("face vertex '" + std::string(record.tokens[k]) + "' is not an integer",
                         {path, record.line});
      }
      if (index < 0 || index >= nv) {
        throw InputError("face " + std::to_string(f) + " refers to vertex " + std::to_string(index) +
                             " but the file has " + std::to_string(nv) + " vertices (indices are 0-based)",
                         {path, record.line});
      }
      corners.push_back(static_cast<int>(index));
    }
    triangulate_polygon(builder.positions, corners, builder.triangles);
  }
  return finish_mesh(std::move(builder), path);
}

}  // namespace io_internal
}  // namespace cohandle
