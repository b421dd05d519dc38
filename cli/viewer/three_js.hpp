#pragma once
// three.js r111 from Debian's libjs-three (/usr/share/javascript/three; $LONGSTREAM_THREE_DIR
// overrides the folder): three.min.js and examples/js/controls/OrbitControls.js, read once
// so the page works with no network. A missing file is one error line naming the package.
#include <string>

namespace longstream::cli::viewer {

struct ThreeJs {
  std::string three_min_js;
  std::string orbit_controls_js;
};

ThreeJs load_three_js();

}  // namespace longstream::cli::viewer
