#include "engine/pose/keyframe_schedule.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace longstream::pose {

KeyframeSchedule::KeyframeSchedule(int64_t stride) : stride_(stride) {
  if (stride < 1)
    throw std::invalid_argument("keyframe stride must be >= 1, got " + std::to_string(stride));
}

KeyframeSchedule::KeyframeSchedule(int64_t stride, std::vector<int64_t> forced) : KeyframeSchedule(stride) {
  for (int64_t frame : forced) force_keyframe(frame);
}

static void check_frame(int64_t frame) {
  if (frame < 0) throw std::invalid_argument("negative frame index " + std::to_string(frame));
}

bool KeyframeSchedule::is_keyframe(int64_t frame) const {
  check_frame(frame);
  return frame % stride_ == 0 || std::binary_search(forced_.begin(), forced_.end(), frame);
}

int64_t KeyframeSchedule::reference(int64_t frame) const {
  check_frame(frame);
  if (frame == 0) return 0;
  const int64_t fixed = ((frame - 1) / stride_) * stride_;
  // The last forced keyframe before `frame`, when it is later than the fixed one.
  auto after = std::lower_bound(forced_.begin(), forced_.end(), frame);
  return after == forced_.begin() ? fixed : std::max(fixed, *std::prev(after));
}

void KeyframeSchedule::force_keyframe(int64_t frame) {
  check_frame(frame);
  if (!forced_.empty() && frame <= forced_.back())
    throw std::invalid_argument("keyframe " + std::to_string(frame) + " forced after keyframe " +
                                std::to_string(forced_.back()));
  if (frame % stride_ != 0) forced_.push_back(frame);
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
