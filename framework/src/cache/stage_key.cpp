#include "cohandle/cache/stage_key.h"

#include <stdexcept>

#include <dlfcn.h>

#include "cohandle/cache/sha256.h"

namespace cohandle {

std::string canonical_json(const nlohmann::json& value) {
  // nlohmann::json keeps object members in a std::map, so dump() writes them sorted; doubles
  // are written in their shortest form that reads back to the same value.
  return value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

StageKey make_stage_key(nlohmann::json components) {
  if (!components.is_object()) throw std::invalid_argument("stage key components must be a JSON object");
  StageKey k;
  k.key = sha256_hex(canonical_json(components));
  k.components = std::move(components);
  return k;
}

nlohmann::json input_ref(const std::string& item, const std::string& sha256) {
  return {{"item", item}, {"sha256", sha256}};
}

std::string shape_sha256(const Shape& shape) {
  Sha256 h;
  h.add(std::string("cohandle-shape-1"));
  h.add(shape.id);
  const Mesh& m = shape.mesh;
  h.add(static_cast<std::uint64_t>(m.V.rows()));
  h.add(m.V.data(), sizeof(double) * static_cast<std::size_t>(m.V.size()));
  h.add(static_cast<std::uint64_t>(m.F.rows()));
  h.add(m.F.data(), sizeof(int) * static_cast<std::size_t>(m.F.size()));
  h.add(static_cast<std::uint64_t>(m.labels.size()));
  for (const std::string& label : m.labels) h.add(label);
  h.add(shape.frame.translation.data(), 3 * sizeof(double));
  h.add(&shape.frame.scale, sizeof(double));
  return h.hex();
}

std::string core_library_path() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&core_library_path), &info) == 0 || info.dli_fname == nullptr) return {};
  return info.dli_fname;
}

}  // namespace cohandle
