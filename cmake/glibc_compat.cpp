// Linked into every executable of a LONGSTREAM_STATIC_LIBSTDCXX build (CMakeLists.txt).
// Debian 12's static libstdc++ refers to arc4random (glibc 2.36) from std::random_device,
// which its string instantiations pull in; the engine never uses random_device. Defined
// here, the executables need only glibc 2.34 (Ubuntu 22.04 has 2.35), not the build
// machine's 2.36. Not declared through <stdlib.h> on purpose (its declaration is noexcept).
#include <sys/random.h>

#include <cstdint>

extern "C" uint32_t arc4random(void) {
  uint32_t value = 0;
  while (getrandom(&value, sizeof value, 0) != static_cast<ssize_t>(sizeof value)) {
  }
  return value;
}
