#include "cohandle/core/format_number.h"

#include <sstream>

namespace cohandle {

std::string format_number(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

}  // namespace cohandle
