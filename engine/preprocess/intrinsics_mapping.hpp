#pragma once
// Known camera intrinsics of the original images mapped to model-input pixels.
//
// The network does not take intrinsics (neither does the official model): given ones
// replace the predicted ones only where intrinsics are used afterwards (depth
// unprojection, exports). The official loader resizes the whole image twice (long side,
// then the squash to multiples of 14; no crop, crop = false), so each axis is a pure
// scale s = model size / original size of the image extent. In the OpenCV pixel
// convention (centre of the top-left pixel at (0, 0)), which depth unprojection uses
// (u = column index), a point x maps to (x + 0.5) * s - 0.5:
//   fx' = fx * sx, cx' = (cx + 0.5) * sx - 0.5, and the same for y with sy.
#include <string>

#include "engine/pose/camera.hpp"

namespace longstream::preprocess {

pose::Intrinsics intrinsics_to_model_pixels(const pose::Intrinsics& original, int source_width, int source_height,
                                            int model_width, int model_height);

// "" when `k` is plausible for a width x height image (OpenCV convention), else why not:
// a focal length that is not finite and positive, fx / fy outside [1/4, 4], or a
// principal point outside the image ([-0.5, W - 0.5] x [-0.5, H - 0.5]).
std::string invalid_intrinsics(const pose::Intrinsics& k, int width, int height);

}  // namespace longstream::preprocess
