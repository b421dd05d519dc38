#pragma once
// Access to the golden reference files in ../shared/golden (CMake option
// LONGSTREAM_GOLDEN_DIR, overridden at run time by $LONGSTREAM_GOLDEN_DIR).
// A missing golden file is a test failure, never a skip.
#include <string>

#include "engine/weights/safetensors.hpp"

namespace longstream::testing {

std::string golden_dir();
// Full path of a golden file; fails the current test (fatally, via exception) if absent.
std::string golden_path(const std::string& relative);
// Opened once per process and cached.
const weights::SafetensorsFile& golden_file(const std::string& relative);
// A fresh, empty temporary directory for this test (removed at process exit is not
// guaranteed; it lives under the build tree's test_tmp/, or $LONGSTREAM_TEST_TMP).
std::string temp_dir(const std::string& label);

}  // namespace longstream::testing
