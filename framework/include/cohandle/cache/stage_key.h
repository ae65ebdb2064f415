#pragma once
// StageKey: the content address of one stage result (docs/cache.md).
//
// A key is the SHA-256 of the canonical JSON of its components: the stage kind, the plugin's
// name, version and library hash, the resolved parameters, the pipeline settings the stage
// reads, and the keys (or content hashes) of its inputs. The components are kept beside the key
// in readable form, in the cache entry and in a run's keys.json, so that `cohandle explain` can
// say why two keys differ.
#include <string>

#include <nlohmann/json.hpp>

#include "cohandle/export.h"
#include "cohandle/model/shape.h"

namespace cohandle {

struct StageKey {
  std::string key;            ///< 64 hex digits: SHA-256 of canonical_json(components)
  nlohmann::json components;  ///< a JSON object; "inputs" holds references {item, sha256} to upstream items
};

/// The JSON text that is hashed: object keys sorted, no whitespace, numbers in their shortest
/// round-trip form (nlohmann's dump of an object, whose keys are kept sorted).
COHANDLE_EXPORT std::string canonical_json(const nlohmann::json& value);

/// The key of `components` (a JSON object). Throws std::invalid_argument when it is not an object.
COHANDLE_EXPORT StageKey make_stage_key(nlohmann::json components);

/// A reference to an upstream item of keys.json, for a key's "inputs": {"item": item, "sha256": sha256}.
/// `sha256` is the upstream key, or the hash of the part of its result this stage reads.
COHANDLE_EXPORT nlohmann::json input_ref(const std::string& item, const std::string& sha256);

/// SHA-256 of what a stage sees of a loaded shape: its id, the mesh arrays V (#V x 3 doubles)
/// and F (#F x 3 ints) as bytes, the per-face labels and the frame. The same file contents give
/// the same hash wherever the file lies; a generated shape hashes like a loaded one.
COHANDLE_EXPORT std::string shape_sha256(const Shape& shape);

/// The path of the loaded libcohandle (found with dladdr), for the key of the core stages.
/// Empty when it cannot be found.
COHANDLE_EXPORT std::string core_library_path();

}  // namespace cohandle
