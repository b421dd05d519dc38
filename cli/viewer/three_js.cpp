#include "cli/viewer/three_js.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace longstream::cli::viewer {

namespace {

std::string read_library_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error("three.js not found: " + path.string() +
                             " is missing (install Debian's libjs-three, or set LONGSTREAM_THREE_DIR to its folder)");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

ThreeJs load_three_js() {
  const char* env = std::getenv("LONGSTREAM_THREE_DIR");
  const std::filesystem::path dir = env && *env ? env : "/usr/share/javascript/three";
  return {read_library_file(dir / "three.min.js"),
          read_library_file(dir / "examples" / "js" / "controls" / "OrbitControls.js")};
}

}  // namespace longstream::cli::viewer
