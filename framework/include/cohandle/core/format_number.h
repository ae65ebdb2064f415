#pragma once
// format_number: a number as messages print it ("0.9", "1e-06", "256").
#include <string>

#include "cohandle/export.h"

namespace cohandle {

/// The shortest form a default-formatted stream gives (6 significant digits).
COHANDLE_EXPORT std::string format_number(double x);

}  // namespace cohandle
