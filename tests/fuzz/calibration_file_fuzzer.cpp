// Fuzzes the calibration file parsers (--calibration: OpenCV YAML/JSON, KITTI, COLMAP
// cameras.txt) and the --intrinsics list through their public interface: each must
// accept the text or throw CalibrationError; what is accepted is finite, has a sane
// declared size, and goes through the plausibility check and the mapping to model
// pixels without throwing or producing non-finite values.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/pose/calibration_file.hpp"
#include "engine/preprocess/intrinsics_mapping.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {
namespace {

void check_accepted(const pose::Calibration& c) {
  for (float v : {c.K.fx, c.K.fy, c.K.cx, c.K.cy})
    if (!std::isfinite(v)) throw InvariantError("accepted a non-finite intrinsic");
  if ((c.width == 0) != (c.height == 0) || c.width < 0 || c.height < 0 || c.width > 1000000 || c.height > 1000000)
    throw InvariantError("accepted an image size outside 1..1e6 (or only one side)");
  if (c.format.empty()) throw InvariantError("accepted without naming the format");
  const int w = c.width ? c.width : 1241, h = c.height ? c.height : 376;
  if (!preprocess::invalid_intrinsics(c.K, w, h).empty()) return;
  const auto m = preprocess::intrinsics_to_model_pixels(c.K, w, h, 518, 154);
  for (float v : {m.fx, m.fy, m.cx, m.cy})
    if (!std::isfinite(v)) throw InvariantError("plausible intrinsics mapped to a non-finite value");
}

}  // namespace

bool calibration_file(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bool accepted = false;
  try {
    check_accepted(pose::parse_calibration(text));
    accepted = true;
  } catch (const pose::CalibrationError&) {
  }
  try {
    check_accepted(pose::parse_intrinsics_list(text));
    accepted = true;
  } catch (const pose::CalibrationError&) {
  }
  return accepted;
}

}  // namespace longstream::fuzz
