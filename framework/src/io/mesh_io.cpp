#include "cohandle/io/mesh_io.h"

#include <algorithm>
#include <cctype>

#include "cohandle/error.h"
#include "reader_support.h"

namespace cohandle {

namespace {

std::string lower_extension(const std::string& path) {
  const std::size_t slash = path.find_last_of("/\\");
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

std::optional<MeshFormat> mesh_format_from_path(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == "obj") return MeshFormat::Obj;
  if (ext == "off") return MeshFormat::Off;
  if (ext == "ply") return MeshFormat::Ply;
  if (ext == "stl") return MeshFormat::Stl;
  if (ext == "gltf") return MeshFormat::Gltf;
  if (ext == "glb") return MeshFormat::Glb;
  return std::nullopt;
}

Mesh read_mesh(const std::string& path) {
  const std::optional<MeshFormat> format = mesh_format_from_path(path);
  if (!format) {
    throw InputError("unknown mesh format '." + lower_extension(path) +
                         "' (supported: .obj, .off, .ply, .stl, .gltf, .glb)",
                     {path});
  }
  switch (*format) {
    case MeshFormat::Obj: return io_internal::read_obj(path);
    case MeshFormat::Off: return io_internal::read_off(path);
    case MeshFormat::Ply: return io_internal::read_ply(path);
    case MeshFormat::Stl: return io_internal::read_stl(path);
    case MeshFormat::Gltf: return io_internal::read_gltf(path, false);
    case MeshFormat::Glb: return io_internal::read_gltf(path, true);
  }
  throw InputError("unknown mesh format", {path});
}

void write_mesh(const std::string& path, const Mesh& mesh) {
  const std::optional<MeshFormat> format = mesh_format_from_path(path);
  if (format == MeshFormat::Obj) return write_obj(path, mesh);
  if (format == MeshFormat::Ply) return write_ply(path, mesh);
  if (format == MeshFormat::Glb) return write_glb(path, mesh);
  throw InputError("cannot write '." + lower_extension(path) + "' files (supported outputs: .obj, .ply, .glb)",
                   {path});
}

}  // namespace cohandle
