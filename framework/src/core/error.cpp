#include "cohandle/error.h"

#include <utility>

namespace cohandle {

namespace {

std::string compose_input_message(const std::string& message, const SourceLocation& where,
                                  const std::string& key_path) {
  std::string text = format_location(where) + "error: ";
  if (!key_path.empty()) text += key_path + ": ";
  return text + message;
}

}  // namespace

Error::Error(const std::string& message) : std::runtime_error(message) {}
Error::~Error() = default;

InputError::InputError(const std::string& message, SourceLocation where, std::string key_path)
    : Error(compose_input_message(message, where, key_path)),
      where_(std::move(where)),
      key_path_(std::move(key_path)),
      message_(message) {}
InputError::InputError(Preformatted, const std::string& what, SourceLocation where)
    : Error(what), where_(std::move(where)), message_(what) {}
InputError::~InputError() = default;

PluginError::PluginError(std::string plugin, std::string stage, const std::string& message)
    : Error("plugin '" + plugin + "'" + (stage.empty() ? std::string() : ", stage '" + stage + "'") +
            ": " + message),
      plugin_(std::move(plugin)),
      stage_(std::move(stage)),
      message_(message) {}
PluginError::~PluginError() = default;

NumericalError::NumericalError(const std::string& message) : Error(message) {}
NumericalError::~NumericalError() = default;

std::string format_location(const SourceLocation& where) {
  if (where.file.empty() && where.line <= 0) return {};
  std::string text = where.file.empty() ? std::string("<input>") : where.file;
  if (where.line > 0) {
    text += ":" + std::to_string(where.line);
    if (where.column > 0) text += ":" + std::to_string(where.column);
  }
  return text + ": ";
}

}  // namespace cohandle
