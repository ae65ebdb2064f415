#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>

#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"

namespace cohandle {

namespace {

// PLY binary_little_endian fixes the byte order; append in that order whatever the host's is.
template <typename T>
void put_le(std::string& out, T value) {
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  const std::uint16_t probe = 1;
  unsigned char first;
  std::memcpy(&first, &probe, 1);
  if (first == 0) {
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(raw[i], raw[sizeof(T) - 1 - i]);
  }
  out.append(reinterpret_cast<const char*>(raw), sizeof(T));
}

}  // namespace

void write_ply(const std::string& path, const Mesh& mesh) {
  const bool labelled = !mesh.labels.empty();
  if (labelled && mesh.labels.size() != static_cast<std::size_t>(mesh.F.rows())) {
    throw InputError("cannot write: the mesh has " + std::to_string(mesh.labels.size()) + " labels for " +
                         std::to_string(mesh.F.rows()) + " faces",
                     {path});
  }
  // Label ids in order of first appearance, so the table reads like the mesh.
  std::map<std::string, std::int32_t> ids;
  std::vector<const std::string*> names;
  std::vector<std::int32_t> face_ids;
  if (labelled) {
    face_ids.reserve(mesh.labels.size());
    for (const std::string& label : mesh.labels) {
      const auto found = ids.emplace(label, static_cast<std::int32_t>(names.size()));
      if (found.second) names.push_back(&found.first->first);
      face_ids.push_back(found.first->second);
    }
  }

  std::string data;
  data += "ply\nformat binary_little_endian 1.0\ncomment written by cohandle\n";
  for (std::size_t i = 0; i < names.size(); ++i) {
    // A newline in a name would end the comment line early; the label stays readable with spaces.
    std::string name = *names[i];
    for (char& c : name) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    data += "comment label " + std::to_string(i) + " " + name + "\n";
  }
  data += "element vertex " + std::to_string(mesh.V.rows()) + "\n";
  data += "property double x\nproperty double y\nproperty double z\n";
  data += "element face " + std::to_string(mesh.F.rows()) + "\n";
  data += "property list uchar int vertex_indices\n";
  if (labelled) data += "property int label\n";
  data += "end_header\n";
  data.reserve(data.size() + static_cast<std::size_t>(mesh.V.rows()) * 24 +
               static_cast<std::size_t>(mesh.F.rows()) * (labelled ? 17 : 13));
  for (Eigen::Index i = 0; i < mesh.V.rows(); ++i) {
    for (int c = 0; c < 3; ++c) put_le<double>(data, mesh.V(i, c));
  }
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    put_le<std::uint8_t>(data, 3);
    for (int c = 0; c < 3; ++c) put_le<std::int32_t>(data, mesh.F(f, c));
    if (labelled) put_le<std::int32_t>(data, face_ids[static_cast<std::size_t>(f)]);
  }

  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError("cannot open for writing (check that the folder exists and is writable)", {path});
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  out.flush();
  if (!out) throw InputError("write failed (disk full?)", {path});
}

}  // namespace cohandle
