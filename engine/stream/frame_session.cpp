#include "engine/stream/frame_session.hpp"

#include <stdexcept>

#include "engine/stream/batch_refresh.hpp"
#include "engine/stream/stream_session.hpp"

namespace longstream::stream {

std::string invalid_setting(const SessionOptions& o) {
  if (o.keyframe_stride < 1) return "--keyframe-stride must be at least 1";
  if (o.mode == SessionMode::BatchRefresh) {
    if (o.refresh < 2) return "batch mode needs --refresh of at least 2";
    return "";
  }
  if (o.refresh == 1 || o.refresh < 0) return "--refresh must be 0 (never) or at least 2";
  // The window trim keeps W - 1 frames besides the anchor.
  if (o.attention == AttentionMode::Window && o.window < 2) return "--window must be at least 2";
  if (o.max_cache_frames < 0) return "--max-cache-frames must not be negative";
  return "";
}

namespace {

const SessionOptions& validated(const SessionOptions& o) {
  if (std::string why = invalid_setting(o); !why.empty()) throw std::invalid_argument(why);
  return o;
}

}  // namespace

FrameSession::FrameSession(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height, int64_t width,
                           const SessionOptions& options)
    : ctx_(ctx),
      weights_(weights),
      options_(validated(options)),
      geo_(model::FrameGeometry::of(weights.config(), height, width)),
      schedule_(options.keyframe_stride) {}

void FrameSession::compose_pose(StreamFrame& f) {
  f.abs_pose_enc = chain_.add(f.rel_pose_enc, f.reference);
  f.w2c = pose::extrinsics_from_encoding(f.abs_pose_enc);
  f.intrinsics = pose::intrinsics_from_encoding(f.abs_pose_enc, int(geo_.height), int(geo_.width));
}

std::unique_ptr<FrameSession> make_session(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height,
                                           int64_t width, const SessionOptions& options) {
  if (options.mode == SessionMode::BatchRefresh)
    return std::make_unique<BatchRefreshSession>(ctx, weights, height, width, options);
  return std::make_unique<StreamSession>(ctx, weights, height, width, options);
}

}  // namespace longstream::stream
