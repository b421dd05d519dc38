#pragma once

namespace longstream {
// "MAJOR.MINOR.PATCH" of the library (CMake's project version).
const char* version();
}  // namespace longstream
