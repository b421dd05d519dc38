#include "engine/preprocess/intrinsics_mapping.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace longstream::preprocess {

pose::Intrinsics intrinsics_to_model_pixels(const pose::Intrinsics& k, int source_width, int source_height,
                                            int model_width, int model_height) {
  if (source_width <= 0 || source_height <= 0 || model_width <= 0 || model_height <= 0)
    throw std::invalid_argument("intrinsics_to_model_pixels: sizes must be positive");
  const double sx = double(model_width) / source_width, sy = double(model_height) / source_height;
  pose::Intrinsics m;
  m.fx = float(double(k.fx) * sx);
  m.fy = float(double(k.fy) * sy);
  m.cx = float((double(k.cx) + 0.5) * sx - 0.5);
  m.cy = float((double(k.cy) + 0.5) * sy - 0.5);
  return m;
}

std::string invalid_intrinsics(const pose::Intrinsics& k, int width, int height) {
  std::ostringstream why;
  if (!std::isfinite(k.fx) || !std::isfinite(k.fy) || !(k.fx > 0) || !(k.fy > 0)) {
    why << "focal lengths must be finite and positive (fx " << k.fx << ", fy " << k.fy << ")";
  } else if (k.fx / k.fy > 4 || k.fy / k.fx > 4) {
    why << "fx " << k.fx << " and fy " << k.fy << " differ by more than a factor of 4";
  } else if (!std::isfinite(k.cx) || !std::isfinite(k.cy) || k.cx < -0.5f || k.cx > float(width) - 0.5f ||
             k.cy < -0.5f || k.cy > float(height) - 0.5f) {
    why << "principal point (" << k.cx << ", " << k.cy << ") lies outside the " << width << "x" << height
        << " image";
  }
  return why.str();
}

}  // namespace longstream::preprocess
