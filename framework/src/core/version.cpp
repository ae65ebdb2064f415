#include "cohandle/version.h"

namespace cohandle {

std::string version() { return COHANDLE_VERSION_STRING; }

}  // namespace cohandle
