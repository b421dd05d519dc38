#pragma once
// The viewer's page (cli/viewer/page/: index.html, viewer.js, viewer.css), embedded in the
// binary at build time by cmake/EmbedFiles.cmake, so `longstream view` needs no files of
// its own at run time (three.js comes from Debian's libjs-three, three_js.hpp).
#include <span>
#include <string_view>

namespace longstream::cli::viewer {

struct EmbeddedFile {
  std::string_view name;   // file name under cli/viewer/page/, e.g. "viewer.js"
  std::string_view bytes;
};

std::span<const EmbeddedFile> embedded_files();

}  // namespace longstream::cli::viewer
