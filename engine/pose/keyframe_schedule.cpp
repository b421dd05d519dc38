#include "engine/pose/keyframe_schedule.hpp"

#include <stdexcept>
#include <string>

namespace longstream::pose {

KeyframeSchedule::KeyframeSchedule(int64_t stride) : stride_(stride) {
  if (stride < 1)
    throw std::invalid_argument("keyframe stride must be >= 1, got " + std::to_string(stride));
}

static void check_frame(int64_t frame) {
  if (frame < 0) throw std::invalid_argument("negative frame index " + std::to_string(frame));
}

bool KeyframeSchedule::is_keyframe(int64_t frame) const {
  check_frame(frame);
  return frame % stride_ == 0;
}

int64_t KeyframeSchedule::reference(int64_t frame) const {
  check_frame(frame);
  if (frame == 0) return 0;
  return ((frame - 1) / stride_) * stride_;
}

std::vector<int32_t> KeyframeSchedule::keyframe_flags(int64_t count) const {
  std::vector<int32_t> out;
  for (int64_t s = 0; s < count; ++s) out.push_back(is_keyframe(s) ? 1 : 0);
  return out;
}

std::vector<int64_t> KeyframeSchedule::references(int64_t count) const {
  std::vector<int64_t> out;
  for (int64_t s = 0; s < count; ++s) out.push_back(reference(s));
  return out;
}

}  // namespace longstream::pose
