#pragma once

#include "longstream/export.hpp"

namespace longstream {
// "MAJOR.MINOR.PATCH" of the library (CMake's project version).
LONGSTREAM_API const char* version();
}  // namespace longstream
