#include <cstdint>
#include <cstring>
#include <fstream>
#include <algorithm>
#include <limits>
#include <map>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include "cohandle/error.h"
#include "cohandle/io/mesh_io.h"

namespace cohandle {

namespace {

void append_bytes(std::vector<unsigned char>& buffer, const void* data, std::size_t size) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  buffer.insert(buffer.end(), bytes, bytes + size);
}

}  // namespace

void write_glb(const std::string& path, const Mesh& mesh) {
  const std::size_t face_count = static_cast<std::size_t>(mesh.F.rows());
  if (!mesh.labels.empty() && mesh.labels.size() != face_count) {
    throw InputError("cannot write: the mesh has " + std::to_string(mesh.labels.size()) + " labels for " +
                         std::to_string(face_count) + " faces",
                     {path});
  }
  // Faces grouped by label, groups in order of first appearance; an unlabelled mesh is one group
  // whose node has no name (so reading it back gives no labels either).
  std::vector<std::string> group_names;
  std::vector<std::vector<Eigen::Index>> group_faces;
  std::map<std::string, std::size_t> group_of;
  for (std::size_t f = 0; f < face_count; ++f) {
    const std::string name = mesh.labels.empty() ? std::string() : mesh.labels[f];
    const auto found = group_of.emplace(name, group_names.size());
    if (found.second) {
      group_names.push_back(name);
      group_faces.emplace_back();
    }
    group_faces[found.first->second].push_back(static_cast<Eigen::Index>(f));
  }

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "cohandle";
  model.buffers.emplace_back();
  std::vector<unsigned char>& buffer = model.buffers[0].data;

  // All nodes share one POSITION accessor holding every vertex, so vertex numbering (and
  // vertices shared between parts) survive the round trip; each node has its own indices.
  std::vector<double> lo(3, std::numeric_limits<double>::max());
  std::vector<double> hi(3, std::numeric_limits<double>::lowest());
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v) {
    for (int c = 0; c < 3; ++c) {
      const float value = static_cast<float>(mesh.V(v, c));
      append_bytes(buffer, &value, sizeof value);
      lo[c] = std::min(lo[c], static_cast<double>(value));
      hi[c] = std::max(hi[c], static_cast<double>(value));
    }
  }
  // glTF forbids empty accessors; a mesh without vertices has no faces to reference them either.
  if (mesh.V.rows() > 0) {
    tinygltf::BufferView position_view;
    position_view.buffer = 0;
    position_view.byteOffset = 0;
    position_view.byteLength = buffer.size();
    position_view.target = TINYGLTF_TARGET_ARRAY_BUFFER;
    model.bufferViews.push_back(position_view);
    tinygltf::Accessor positions;
    positions.bufferView = 0;
    positions.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    positions.type = TINYGLTF_TYPE_VEC3;
    positions.count = static_cast<std::size_t>(mesh.V.rows());
    positions.minValues = lo;  // required by glTF for POSITION
    positions.maxValues = hi;
    model.accessors.push_back(positions);
  }

  tinygltf::Scene scene;
  for (std::size_t g = 0; g < group_names.size(); ++g) {
    const std::size_t index_offset = buffer.size();
    for (const Eigen::Index f : group_faces[g]) {
      for (int c = 0; c < 3; ++c) {
        const std::uint32_t v = static_cast<std::uint32_t>(mesh.F(f, c));
        append_bytes(buffer, &v, sizeof v);
      }
    }
    tinygltf::BufferView index_view;
    index_view.buffer = 0;
    index_view.byteOffset = index_offset;
    index_view.byteLength = buffer.size() - index_offset;
    index_view.target = TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER;
    model.bufferViews.push_back(index_view);
    tinygltf::Accessor index_accessor;
    index_accessor.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
    index_accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    index_accessor.type = TINYGLTF_TYPE_SCALAR;
    index_accessor.count = group_faces[g].size() * 3;
    model.accessors.push_back(index_accessor);

    tinygltf::Primitive primitive;
    primitive.attributes["POSITION"] = 0;
    primitive.indices = static_cast<int>(model.accessors.size()) - 1;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    tinygltf::Mesh gltf_mesh;
    gltf_mesh.name = group_names[g];
    gltf_mesh.primitives.push_back(primitive);
    tinygltf::Node node;
    node.name = group_names[g];
    node.mesh = static_cast<int>(model.meshes.size());
    model.meshes.push_back(gltf_mesh);
    scene.nodes.push_back(static_cast<int>(model.nodes.size()));
    model.nodes.push_back(node);
  }
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError("cannot open for writing (check that the folder exists and is writable)", {path});
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, out, /*prettyPrint=*/false, /*writeBinary=*/true)) {
    throw InputError("GLB serialisation failed", {path});
  }
  out.flush();
  if (!out) throw InputError("write failed (disk full?)", {path});
}

}  // namespace cohandle
