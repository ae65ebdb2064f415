#include <string>

#include "cohandle/model/handle_model.h"

namespace cohandle {

std::string numbered_handle_name(const std::string& base, int k) { return base + "#" + std::to_string(k); }

std::string numbered_handle_base(const std::string& name) {
  const std::size_t hash = name.rfind('#');
  const std::size_t colon = name.rfind(':');
  if (hash == std::string::npos || (colon != std::string::npos && hash < colon) || hash + 1 == name.size() ||
      name.find_first_not_of("0123456789", hash + 1) != std::string::npos) {
    return "";
  }
  return name.substr(0, hash);
}

}  // namespace cohandle
