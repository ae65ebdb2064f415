#include "reader_support.h"

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cohandle/error.h"

namespace cohandle {
namespace io_internal {

std::string read_file_bytes(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw InputError("file not found (check the path)", {path});
  }
  if (!std::filesystem::is_regular_file(status)) {
    throw InputError("not a regular file (give the path of a mesh file, not a folder)", {path});
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open for reading (check the file's permissions)", {path});
  const std::uintmax_t size = std::filesystem::file_size(path, ec);
  std::string bytes;
  if (!ec) bytes.resize(static_cast<std::size_t>(size));
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (in.bad() || in.gcount() != static_cast<std::streamsize>(bytes.size())) {
    throw InputError("read failed (the file may be on a failing device, or changed while it was read)", {path});
  }
  return bytes;
}

Mesh finish_mesh(MeshBuilder&& builder, const std::string& path) {
  if (builder.triangles.empty()) {
    throw InputError("the mesh has no faces (a file with only points or lines cannot be used; export the surface)",
                     {path});
  }
  if (!builder.labels.empty() && builder.labels.size() != builder.triangles.size()) {
    throw InputError("internal: " + std::to_string(builder.labels.size()) + " labels for " +
                         std::to_string(builder.triangles.size()) + " triangles",
                     {path});
  }
  Mesh mesh;
  mesh.V.resize(static_cast<Eigen::Index>(builder.positions.size()), 3);
  for (std::size_t i = 0; i < builder.positions.size(); ++i) {
    for (int c = 0; c < 3; ++c) mesh.V(static_cast<Eigen::Index>(i), c) = builder.positions[i][c];
  }
  mesh.F.resize(static_cast<Eigen::Index>(builder.triangles.size()), 3);
  for (std::size_t f = 0; f < builder.triangles.size(); ++f) {
    for (int c = 0; c < 3; ++c) mesh.F(static_cast<Eigen::Index>(f), c) = builder.triangles[f][c];
  }
  mesh.labels = std::move(builder.labels);
  return mesh;
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::size_t stop = end;
    if (stop > start && text[stop - 1] == '\r') --stop;
    lines.push_back(text.substr(start, stop - start));
    start = end + 1;
  }
  return lines;
}

std::vector<std::string_view> split_tokens(std::string_view line, bool strip_comment) {
  if (strip_comment) {
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
  }
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' ||
                               line[i] == '\v')) {
      ++i;
    }
    const std::size_t start = i;
    while (i < line.size() && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r' || line[i] == '\f' ||
                                line[i] == '\v')) {
      ++i;
    }
    if (i > start) tokens.push_back(line.substr(start, i - start));
  }
  return tokens;
}

bool parse_double(std::string_view token, double* value) {
  // strtod needs a terminated string; tokens are short, so a small local copy is cheap.
  char buffer[128];
  if (token.empty() || token.size() >= sizeof(buffer)) return false;
  token.copy(buffer, token.size());
  buffer[token.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const double parsed = std::strtod(buffer, &end);
  if (end != buffer + token.size()) return false;
  *value = parsed;
  return true;
}

bool parse_long(std::string_view token, long long* value) {
  char buffer[32];
  if (token.empty() || token.size() >= sizeof(buffer)) return false;
  token.copy(buffer, token.size());
  buffer[token.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const long long parsed = std::strtoll(buffer, &end, 10);
  if (end != buffer + token.size() || errno == ERANGE) return false;
  *value = parsed;
  return true;
}

void check_text(std::string_view bytes, const std::string& path, const std::string& format) {
  const std::size_t nul = bytes.find('\0');
  if (nul == std::string_view::npos) return;
  const bool utf16 = bytes.size() >= 2 && ((static_cast<unsigned char>(bytes[0]) == 0xFF &&
                                            static_cast<unsigned char>(bytes[1]) == 0xFE) ||
                                           (static_cast<unsigned char>(bytes[0]) == 0xFE &&
                                            static_cast<unsigned char>(bytes[1]) == 0xFF));
  throw InputError(utf16 ? "the file is UTF-16 text; " + format + " files are read as ASCII/UTF-8, so save it again as such"
                         : "byte " + std::to_string(nul) + " is a NUL: this is binary data, not " + format +
                               " text (another format under this extension?)",
                   {path});
}

}  // namespace io_internal
}  // namespace cohandle
