#pragma once
// Fixed-stride keyframe schedule (spec section 9.1; official KeyframeSelector in
// "fixed" mode with force_first): frames 0, K, 2K, ... are keyframes. The reference of
// frame s >= 1 is the last keyframe strictly before s (so a keyframe references the
// previous keyframe); frame 0 references itself. All indices are global.
#include <cstdint>
#include <vector>

namespace longstream::pose {

class KeyframeSchedule {
 public:
  explicit KeyframeSchedule(int64_t stride);  // throws std::invalid_argument if < 1

  int64_t stride() const { return stride_; }
  bool is_keyframe(int64_t frame) const;
  int64_t reference(int64_t frame) const;

  // The first `count` flags / references, as the official selector's tensors.
  std::vector<int32_t> keyframe_flags(int64_t count) const;
  std::vector<int64_t> references(int64_t count) const;

 private:
  int64_t stride_;
};

}  // namespace longstream::pose
