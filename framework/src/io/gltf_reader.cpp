// glTF 2.0 (.gltf and .glb) through tinygltf. The Debian libtinygltf already holds the
// implementation, so only the declarations are included here.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include "cohandle/error.h"
#include "reader_support.h"

namespace cohandle {
namespace io_internal {

namespace {

// Geometry is all we read; textures are accepted and skipped without decoding.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                void*) {
  return true;
}

Eigen::Matrix4d local_transform(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c) {
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[4 * c + r];  // glTF matrices are column-major
    }
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3) {
    t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  }
  if (node.rotation.size() == 4) {
    // glTF stores quaternions as (x, y, z, w).
    t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  }
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t.matrix();
}

// Checked access to an accessor's elements: bounds against the buffer are verified once here.
struct AccessorView {
  const unsigned char* data = nullptr;
  std::size_t count = 0;
  std::size_t stride = 0;
};

AccessorView view_accessor(const tinygltf::Model& model, int index, const std::string& what,
                           const std::string& path) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) {
    throw InputError(what + " refers to accessor " + std::to_string(index) + ", which does not exist", {path});
  }
  const tinygltf::Accessor& accessor = model.accessors[index];
  if (accessor.sparse.isSparse) {
    throw InputError(what + " uses a sparse accessor, which is not supported; re-export without sparse storage",
                     {path});
  }
  if (accessor.bufferView < 0 || accessor.bufferView >= static_cast<int>(model.bufferViews.size())) {
    throw InputError(what + ": accessor " + std::to_string(index) + " has no valid bufferView", {path});
  }
  const tinygltf::BufferView& view = model.bufferViews[accessor.bufferView];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) {
    throw InputError(what + ": bufferView " + std::to_string(accessor.bufferView) + " has no valid buffer", {path});
  }
  const tinygltf::Buffer& buffer = model.buffers[view.buffer];
  const int element_size = tinygltf::GetComponentSizeInBytes(accessor.componentType) *
                           tinygltf::GetNumComponentsInType(accessor.type);
  if (element_size <= 0) throw InputError(what + ": accessor " + std::to_string(index) + " has an unknown type", {path});
  AccessorView out;
  out.count = accessor.count;
  out.stride = view.byteStride > 0 ? view.byteStride : static_cast<std::size_t>(element_size);
  const std::size_t start = view.byteOffset + accessor.byteOffset;
  const std::size_t needed = out.count == 0 ? 0 : out.stride * (out.count - 1) + element_size;
  if (start + needed > view.byteOffset + view.byteLength || view.byteOffset + view.byteLength > buffer.data.size()) {
    throw InputError(what + ": accessor " + std::to_string(index) +
                         " reaches past the end of its buffer (truncated or corrupt file; re-export it)",
                     {path});
  }
  out.data = buffer.data.data() + start;
  return out;
}

std::uint32_t read_index(const unsigned char* at, int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *at;
    case TINYGLTF_COMPONENT_TYPE_BYTE: return static_cast<std::uint32_t>(static_cast<std::int8_t>(*at));
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, at, 2);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, at, 2);
      return static_cast<std::uint32_t>(v);
    }
    case TINYGLTF_COMPONENT_TYPE_INT: {
      std::int32_t v;
      std::memcpy(&v, at, 4);
      return static_cast<std::uint32_t>(v);
    }
    default: {
      std::uint32_t v;
      std::memcpy(&v, at, 4);
      return v;
    }
  }
}

// Triangle corner lists (as positions in the primitive's vertex order) for each drawing mode.
std::vector<std::array<std::uint32_t, 3>> primitive_triangles(const std::vector<std::uint32_t>& order, int mode) {
  std::vector<std::array<std::uint32_t, 3>> out;
  const std::size_t n = order.size();
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (std::size_t i = 0; i + 2 < n; i += 3) out.push_back({order[i], order[i + 1], order[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    // Every other triangle of a strip is flipped so all keep the winding of the first.
    for (std::size_t i = 0; i + 2 < n; ++i) {
      if (i % 2 == 0) {
        out.push_back({order[i], order[i + 1], order[i + 2]});
      } else {
        out.push_back({order[i + 1], order[i], order[i + 2]});
      }
    }
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (std::size_t i = 1; i + 1 < n; ++i) out.push_back({order[0], order[i], order[i + 1]});
  }
  return out;
}

}  // namespace

Mesh read_gltf(const std::string& path, bool binary) {
  read_file_bytes(path);  // uniform messages for a missing or unreadable file
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skip_image, nullptr);
  tinygltf::Model model;
  std::string err;
  std::string warn;
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok) {
    while (!err.empty() && (err.back() == '\n' || err.back() == ' ')) err.pop_back();
    throw InputError("cannot parse " + std::string(binary ? "GLB" : "glTF") + ": " +
                         (err.empty() ? std::string("unknown error") : err),
                     {path});
  }

  // Roots: the default scene's, else the first scene's, else every node nobody points to.
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int scene = model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())
                          ? model.defaultScene
                          : 0;
    roots = model.scenes[scene].nodes;
  } else {
    std::vector<bool> is_child(model.nodes.size(), false);
    for (const tinygltf::Node& node : model.nodes) {
      for (const int child : node.children) {
        if (child >= 0 && child < static_cast<int>(is_child.size())) is_child[child] = true;
      }
    }
    for (std::size_t i = 0; i < model.nodes.size(); ++i) {
      if (!is_child[i]) roots.push_back(static_cast<int>(i));
    }
  }

  MeshBuilder builder;
  struct SharedPositions {
    int accessor;
    Eigen::Matrix4d world;
    std::size_t base;
  };
  std::vector<SharedPositions> shared_positions;
  bool any_name = false;
  std::vector<bool> on_path(model.nodes.size(), false);
  std::function<void(int, const Eigen::Matrix4d&)> visit = [&](int index, const Eigen::Matrix4d& parent) {
    if (index < 0 || index >= static_cast<int>(model.nodes.size())) {
      throw InputError("scene refers to node " + std::to_string(index) + ", which does not exist", {path});
    }
    if (on_path[index]) {
      throw InputError("node " + std::to_string(index) + " is its own ancestor (the node hierarchy has a cycle)",
                       {path});
    }
    on_path[index] = true;
    const tinygltf::Node& node = model.nodes[index];
    const Eigen::Matrix4d world = parent * local_transform(node);
    if (node.mesh >= 0) {
      if (node.mesh >= static_cast<int>(model.meshes.size())) {
        throw InputError("node " + std::to_string(index) + " refers to mesh " + std::to_string(node.mesh) +
                             ", which does not exist",
                         {path});
      }
      const tinygltf::Mesh& mesh = model.meshes[node.mesh];
      std::string label = node.name;
      if (label.empty()) label = mesh.name;
      any_name = any_name || !label.empty();
      if (label.empty()) label = "node-" + std::to_string(index);
      for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
        const tinygltf::Primitive& primitive = mesh.primitives[p];
        const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            mode != TINYGLTF_MODE_TRIANGLE_FAN) {
          continue;  // points and lines have no surface
        }
        const std::string what = "mesh " + std::to_string(node.mesh) + " primitive " + std::to_string(p);
        const auto position = primitive.attributes.find("POSITION");
        if (position == primitive.attributes.end()) throw InputError(what + " has no POSITION attribute", {path});
        const AccessorView positions = view_accessor(model, position->second, what + " POSITION", path);
        const tinygltf::Accessor& pa = model.accessors[position->second];
        if (pa.type != TINYGLTF_TYPE_VEC3 || pa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) {
          throw InputError(what + ": POSITION must be float VEC3 (quantized positions are not supported)", {path});
        }
        // Primitives that share a POSITION accessor under the same transform share vertices.
        std::size_t base = builder.positions.size();
        bool shared = false;
        for (const SharedPositions& seen : shared_positions) {
          if (seen.accessor == position->second && seen.world == world) {
            base = seen.base;
            shared = true;
            break;
          }
        }
        if (!shared) shared_positions.push_back({position->second, world, base});
        for (std::size_t v = 0; v < positions.count && !shared; ++v) {
          float xyz[3];
          std::memcpy(xyz, positions.data + v * positions.stride, sizeof xyz);
          const Eigen::Vector4d q = world * Eigen::Vector4d(xyz[0], xyz[1], xyz[2], 1.0);
          if (!std::isfinite(q[0]) || !std::isfinite(q[1]) || !std::isfinite(q[2])) {
            throw InputError(what + " vertex " + std::to_string(v) + " has a NaN or infinite coordinate", {path});
          }
          builder.positions.push_back({q[0], q[1], q[2]});
        }
        std::vector<std::uint32_t> order;
        if (primitive.indices >= 0) {
          const AccessorView indices = view_accessor(model, primitive.indices, what + " indices", path);
          const int type = model.accessors[primitive.indices].componentType;
          if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
              type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT && type != TINYGLTF_COMPONENT_TYPE_BYTE &&
              type != TINYGLTF_COMPONENT_TYPE_SHORT && type != TINYGLTF_COMPONENT_TYPE_INT) {
            throw InputError(what + ": indices must have an integer component type", {path});
          }
          order.reserve(indices.count);
          for (std::size_t i = 0; i < indices.count; ++i) {
            const std::uint32_t value = read_index(indices.data + i * indices.stride, type);
            if (value >= positions.count) {
              throw InputError(what + " index " + std::to_string(i) + " refers to vertex " +
                                   std::to_string(static_cast<std::int64_t>(static_cast<std::int32_t>(value))) +
                                   " but the primitive has " + std::to_string(positions.count) + " vertices",
                               {path});
            }
            order.push_back(value);
          }
        } else {
          order.resize(positions.count);
          for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<std::uint32_t>(i);
        }
        if (mode == TINYGLTF_MODE_TRIANGLES && order.size() % 3 != 0) {
          throw InputError(what + " has " + std::to_string(order.size()) +
                               " triangle corners, not a multiple of 3 (corrupt file; re-export it)",
                           {path});
        }
        // A negative determinant mirrors the geometry; swap two corners to keep faces pointing out.
        const bool mirrored = world.topLeftCorner<3, 3>().determinant() < 0;
        for (const auto& t : primitive_triangles(order, mode)) {
          const int a = static_cast<int>(base + t[0]);
          const int b = static_cast<int>(base + t[1]);
          const int c = static_cast<int>(base + t[2]);
          builder.triangles.push_back(mirrored ? std::array<int, 3>{a, c, b} : std::array<int, 3>{a, b, c});
          builder.labels.push_back(label);
        }
      }
    }
    for (const int child : node.children) visit(child, world);
    on_path[index] = false;
  };
  for (const int root : roots) visit(root, Eigen::Matrix4d::Identity());
  // Like OBJ without groups: when nothing is named, invented "node-<i>" labels carry no meaning.
  if (!any_name) builder.labels.clear();
  return finish_mesh(std::move(builder), path);
}

}  // namespace io_internal
}  // namespace cohandle
