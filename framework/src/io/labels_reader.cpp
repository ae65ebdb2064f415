#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"
#include "reader_support.h"

namespace cohandle {

std::vector<std::string> read_labels(const std::string& path, std::size_t face_count) {
  const std::string bytes = io_internal::read_file_bytes(path);
  io_internal::check_text(bytes, path, "labels");
  std::vector<std::string> labels;
  labels.reserve(face_count);
  for (const std::string_view raw : io_internal::split_lines(bytes)) {
    const std::size_t first = raw.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || raw[first] == '#') continue;
    const std::size_t last = raw.find_last_not_of(" \t\r");
    labels.emplace_back(raw.substr(first, last - first + 1));
  }
  if (labels.size() != face_count) {
    throw InputError("the labels file has " + std::to_string(labels.size()) + " labels but the mesh has " +
                         std::to_string(face_count) +
                         " faces (after triangulation); write one label per triangle, in face order (blank lines and "
                         "# comments are not labels)",
                     {path});
  }
  return labels;
}

}  // namespace cohandle
