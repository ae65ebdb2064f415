#pragma once
// The plugin manifest: what a stage plugin exports, and the macro that builds it.
//
// A plugin is a shared library that exports one C function, `cohandle_plugin_manifest`,
// returning a pointer to a static `cohandle_plugin_manifest`. Its first two fields are the
// plugin ABI version the library was compiled against; the host reads them before anything
// else and refuses the library when the major differs or the minor is newer than its own.
//
// Writing a plugin:
//
//   #include <cohandle/plugin/manifest.h>
//
//   class MySegmenter : public cohandle::Segmenter {
//    public:
//     explicit MySegmenter(const nlohmann::json& params);   // validated, defaults filled in
//     cohandle::Segmentation segment(const cohandle::Collection&,
//                                    const cohandle::StageContext&) override;
//   };
//
//   COHANDLE_PLUGIN("my-plugin", "1.0.0", "What the plugin is for") {
//     cohandle::ParamSchema schema;
//     schema.add_double("threshold", 0.5, "what it does", 0.0, 1.0);
//     registrar.add<MySegmenter>("my-segmenter", "one-line description", schema);
//   }
//
// Every entry point catches all exceptions and hands their message to the host, so that no
// exception crosses the library boundary: a plugin that throws is reported as a PluginError.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <exception>
#include <functional>
#include <string>
#include <type_traits>
#include <vector>

#include <nlohmann/json.hpp>

#include "cohandle/params/param_schema.h"
#include "cohandle/stages/abstractor.h"
#include "cohandle/stages/clusterer.h"
#include "cohandle/stages/deformer.h"
#include "cohandle/stages/propagator.h"
#include "cohandle/stages/segmenter.h"
#include "cohandle/stages/stage.h"
#include "cohandle/version.h"

extern "C" {

struct cohandle_stage_entry {
  const char* kind;         ///< "segment", "abstract", "cluster", "propagate" or "deform"
  const char* name;         ///< unique among the stages of its kind, e.g. "given-labels"
  const char* description;  ///< one line
  const char* schema_json;  ///< the stage's ParamSchema as JSON text
};

struct cohandle_plugin_manifest {
  std::uint32_t abi_major;  ///< COHANDLE_PLUGIN_ABI_MAJOR the plugin was compiled with
  std::uint32_t abi_minor;  ///< COHANDLE_PLUGIN_ABI_MINOR the plugin was compiled with
  const char* name;
  const char* version;
  const char* description;
  const char* error;  ///< non-null when the plugin could not build its stage list
  std::uint32_t stage_count;
  const cohandle_stage_entry* stages;
  /// Creates stage `index` from its parameters (JSON object text, validated by the host and
  /// with every default filled in). Returns a `cohandle::Stage*` as void*, or null after
  /// writing a NUL-terminated reason of at most `error_size` bytes into `error`.
  void* (*create_stage)(std::uint32_t index, const char* params_json, char* error,
                        std::size_t error_size);
  /// Destroys a stage made by create_stage, inside the library that allocated it.
  void (*destroy_stage)(void* stage);
};

}  // extern "C"

/// The exported symbol's name.
#define COHANDLE_PLUGIN_MANIFEST_SYMBOL "cohandle_plugin_manifest"

namespace cohandle {

namespace detail {

template <class T>
constexpr StageKind stage_kind_of() {
  static_assert(std::is_base_of_v<Segmenter, T> || std::is_base_of_v<Abstractor, T> ||
                    std::is_base_of_v<Clusterer, T> || std::is_base_of_v<Propagator, T> ||
                    std::is_base_of_v<Deformer, T>,
                "a stage class must derive from one of the stage interfaces (cohandle::Segmenter, "
                "cohandle::Abstractor, cohandle::Clusterer, cohandle::Propagator, cohandle::Deformer)");
  if constexpr (std::is_base_of_v<Segmenter, T>) {
    return StageKind::Segment;
  } else if constexpr (std::is_base_of_v<Abstractor, T>) {
    return StageKind::Abstract;
  } else if constexpr (std::is_base_of_v<Clusterer, T>) {
    return StageKind::Cluster;
  } else if constexpr (std::is_base_of_v<Propagator, T>) {
    return StageKind::Propagate;
  } else {
    return StageKind::Deform;
  }
}

struct StageRecord {
  std::string kind;
  std::string name;
  std::string description;
  std::string schema_json;
  std::function<Stage*(const nlohmann::json&)> create;
};

}  // namespace detail

/// Collects the stages of a plugin inside COHANDLE_PLUGIN's body.
class PluginRegistrar {
 public:
  /// Registers stage class `T` (derived from a stage interface, constructible from the
  /// parameters as a JSON object) under `name`, with its parameter schema.
  template <class T>
  void add(const std::string& name, const std::string& description, const ParamSchema& schema) {
    std::string why;
    if (!schema.is_valid(&why)) throw std::invalid_argument("stage '" + name + "': " + why);
    nlohmann::json schema_json = schema;
    records_.push_back({to_string(detail::stage_kind_of<T>()), name, description, schema_json.dump(),
                        [](const nlohmann::json& params) -> Stage* { return new T(params); }});
  }

  std::vector<detail::StageRecord>& records() { return records_; }

 private:
  std::vector<detail::StageRecord> records_;
};

namespace detail {

/// Builds and owns a plugin's manifest; one per plugin library.
class ManifestHolder {
 public:
  ManifestHolder(const char* name, const char* version, const char* description,
                 void (*register_stages)(PluginRegistrar&)) {
    manifest_.abi_major = COHANDLE_PLUGIN_ABI_MAJOR;
    manifest_.abi_minor = COHANDLE_PLUGIN_ABI_MINOR;
    manifest_.name = name;
    manifest_.version = version;
    manifest_.description = description;
    manifest_.error = nullptr;
    manifest_.stage_count = 0;
    manifest_.stages = nullptr;
    manifest_.create_stage = &ManifestHolder::create_stage;
    manifest_.destroy_stage = &ManifestHolder::destroy_stage;
    try {
      PluginRegistrar registrar;
      register_stages(registrar);
      records_ = std::move(registrar.records());
      for (const StageRecord& r : records_) {
        entries_.push_back({r.kind.c_str(), r.name.c_str(), r.description.c_str(), r.schema_json.c_str()});
      }
      manifest_.stage_count = static_cast<std::uint32_t>(entries_.size());
      manifest_.stages = entries_.data();
    } catch (const std::exception& e) {
      error_ = e.what();
      manifest_.error = error_.c_str();
    } catch (...) {
      error_ = "unknown exception while registering stages";
      manifest_.error = error_.c_str();
    }
    instance() = this;
  }

  const cohandle_plugin_manifest* manifest() const { return &manifest_; }

 private:
  static ManifestHolder*& instance() {
    static ManifestHolder* holder = nullptr;
    return holder;
  }

  static void write_error(const std::string& message, char* error, std::size_t error_size) {
    if (error == nullptr || error_size == 0) return;
    std::size_t n = message.size() < error_size - 1 ? message.size() : error_size - 1;
    std::memcpy(error, message.data(), n);
    error[n] = '\0';
  }

  static void* create_stage(std::uint32_t index, const char* params_json, char* error,
                            std::size_t error_size) {
    try {
      ManifestHolder* self = instance();
      if (self == nullptr || index >= self->records_.size()) {
        write_error("no stage with index " + std::to_string(index), error, error_size);
        return nullptr;
      }
      nlohmann::json params = nlohmann::json::parse(params_json ? params_json : "{}");
      return static_cast<void*>(self->records_[index].create(params));
    } catch (const std::exception& e) {
      write_error(e.what(), error, error_size);
    } catch (...) {
      write_error("unknown exception while creating the stage", error, error_size);
    }
    return nullptr;
  }

  static void destroy_stage(void* stage) {
    try {
      delete static_cast<Stage*>(stage);
    } catch (...) {
      // A destructor that throws is a plugin bug; the host must not be taken down by it.
    }
  }

  cohandle_plugin_manifest manifest_{};
  std::vector<StageRecord> records_;
  std::vector<cohandle_stage_entry> entries_;
  std::string error_;
};

}  // namespace detail
}  // namespace cohandle

#define COHANDLE_PLUGIN(NAME, VERSION, DESCRIPTION)                                          \
  static void cohandle_register_stages_(::cohandle::PluginRegistrar& registrar);            \
  extern "C" __attribute__((visibility("default"))) const ::cohandle_plugin_manifest*        \
  cohandle_plugin_manifest() {                                                               \
    static ::cohandle::detail::ManifestHolder holder(NAME, VERSION, DESCRIPTION,             \
                                                     &cohandle_register_stages_);            \
    return holder.manifest();                                                                \
  }                                                                                          \
  static void cohandle_register_stages_([[maybe_unused]] ::cohandle::PluginRegistrar& registrar)
