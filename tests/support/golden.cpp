#include "tests/support/golden.hpp"

#include "tests/support/temp_root.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace longstream::testing {

std::string golden_dir() {
  if (const char* env = std::getenv("LONGSTREAM_GOLDEN_DIR"); env && *env) return env;
  return LONGSTREAM_GOLDEN_DIR_DEFAULT;
}

std::string golden_path(const std::string& relative) {
  std::filesystem::path p = std::filesystem::path(golden_dir()) / relative;
  if (!std::filesystem::exists(p)) {
    ADD_FAILURE() << "golden file missing: " << p.string()
                  << " (set LONGSTREAM_GOLDEN_DIR or the CMake option LONGSTREAM_GOLDEN_DIR)";
    throw std::runtime_error("golden file missing: " + p.string());
  }
  return p.string();
}

const weights::SafetensorsFile& golden_file(const std::string& relative) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<weights::SafetensorsFile>> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto& slot = cache[relative];
  if (!slot) slot = std::make_unique<weights::SafetensorsFile>(weights::SafetensorsFile::open(golden_path(relative)));
  return *slot;
}

std::string temp_dir(const std::string& label) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = label;
  if (info) name += std::string("_") + info->test_suite_name() + "_" + info->name();
  // ctest runs every test in its own process, in parallel: suite-level folders (no current
  // test) must not be shared between processes.
  else name += "_pid" + std::to_string(::getpid());
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  std::filesystem::path p = test_tmp_root() / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

}  // namespace longstream::testing
