#pragma once
// Fixed-stride keyframe schedule (spec section 9.1; official KeyframeSelector in
// "fixed" mode with force_first): frames 0, K, 2K, ... are keyframes. The reference of
// frame s >= 1 is the last keyframe strictly before s (so a keyframe references the
// previous keyframe); frame 0 references itself. All indices are global.
//
// Beyond the official schedule, frames can be forced to be keyframes (a live source's
// reconnect after a long gap, docs/streaming.md "Gaps in a live stream"): they join the
// fixed ones, the fixed grid K, 2K, ... goes on unchanged. The forced frames are the
// schedule's whole state besides K (a checkpoint saves forced() and rebuilds it).
#include <cstdint>
#include <vector>

namespace longstream::pose {

class KeyframeSchedule {
 public:
  explicit KeyframeSchedule(int64_t stride);  // throws std::invalid_argument if < 1
  // A saved schedule: `forced` as forced() returned it (ascending, no duplicates, >= 0).
  KeyframeSchedule(int64_t stride, std::vector<int64_t> forced);

  int64_t stride() const { return stride_; }
  bool is_keyframe(int64_t frame) const;
  int64_t reference(int64_t frame) const;

  // Makes `frame` a keyframe. Frames are forced in increasing order, each later than the
  // last one forced (std::invalid_argument otherwise); forcing a fixed keyframe is a no-op.
  void force_keyframe(int64_t frame);
  // The forced keyframes that are not fixed ones, ascending.
  const std::vector<int64_t>& forced() const { return forced_; }

  // The first `count` flags / references, as the official selector's tensors.
  std::vector<int32_t> keyframe_flags(int64_t count) const;
  std::vector<int64_t> references(int64_t count) const;

 private:
  int64_t stride_;
  std::vector<int64_t> forced_;
};

}  // namespace longstream::pose
