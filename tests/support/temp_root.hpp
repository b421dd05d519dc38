#pragma once
// Where tests write temporary files: $LONGSTREAM_TEST_TMP if set (the device check runs
// the test executables from a bundle, far from their build tree), else the build tree's
// test_tmp/.
#include <cstdlib>
#include <filesystem>

namespace longstream::testing {

inline std::filesystem::path test_tmp_root() {
  if (const char* env = std::getenv("LONGSTREAM_TEST_TMP"); env && *env) return env;
  return std::filesystem::path(LONGSTREAM_BINARY_DIR) / "test_tmp";
}

}  // namespace longstream::testing
