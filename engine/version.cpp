#include "engine/version.hpp"
namespace longstream {
const char* version() { return LONGSTREAM_VERSION; }
}  // namespace longstream
