#include "engine/stream/batch_refresh.hpp"

#include <algorithm>
#include <stdexcept>

namespace longstream::stream {

BatchRefreshSession::BatchRefreshSession(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height,
                                         int64_t width, const SessionOptions& options)
    : FrameSession(ctx, weights, height, width, options),
      chunk_((options.refresh - 1) * options.keyframe_stride + 1) {}

uint64_t BatchRefreshSession::device_bytes() const {
  uint64_t total = 0;
  for (const auto& entry : forwards_) total += entry.second->compiled().activation_bytes();
  return total;
}

model::BatchForward& BatchRefreshSession::forward_for(int64_t frames) {
  auto& f = forwards_[frames];
  if (!f) {
    model::BatchForwardOptions o;
    o.mask = options_.attention == AttentionMode::Window ? graph::ops::AttentionMask::Window : graph::ops::AttentionMask::BlockCausal;
    o.window = options_.window;
    o.dense_outputs = options_.dense_outputs;
    o.timestamps = options_.timestamps;
    f = std::make_unique<model::BatchForward>(ctx_, weights_, frames, geo_.height, geo_.width, o);
  }
  return *f;
}

std::vector<StreamFrame> BatchRefreshSession::push(std::span<const float> image) {
  const size_t frame = size_t(3 * geo_.height * geo_.width);
  if (image.size() != frame) throw std::invalid_argument("frame has the wrong size for this session");
  buffer_.insert(buffer_.end(), image.begin(), image.end());
  ++pushed_;
  if (int64_t(buffer_.size() / frame) < chunk_) return {};
  auto out = run_chunk();
  // The chunk's last frame opens the next chunk.
  buffer_.erase(buffer_.begin(), buffer_.end() - long(frame));
  start_ += chunk_ - 1;
  return out;
}

std::vector<StreamFrame> BatchRefreshSession::finish() {
  const size_t frame = size_t(3 * geo_.height * geo_.width);
  const int64_t n = int64_t(buffer_.size() / frame);
  // A one-frame tail after a full chunk is that chunk's last frame: nothing new.
  if (n == 0 || (chunks_done_ > 0 && n == 1)) return {};
  auto out = run_chunk();
  buffer_.clear();
  return out;
}

std::vector<StreamFrame> BatchRefreshSession::run_chunk() {
  const size_t frame = size_t(3 * geo_.height * geo_.width);
  const int64_t n = int64_t(buffer_.size() / frame);
  std::vector<int> kf(static_cast<size_t>(n)), ref(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) {
    const int64_t s = start_ + i;
    kf[size_t(i)] = schedule_.is_keyframe(s) ? 1 : 0;
    ref[size_t(i)] = int(std::clamp<int64_t>(schedule_.reference(s) - start_, 0, n - 1));
  }
  if (chunks_done_ > 0) {  // the overlap frame starts a new segment
    kf[0] = 1;
    ref[0] = 0;
  }
  model::BatchForward& fwd = forward_for(n);
  fwd.run(buffer_, kf, ref);
  last_ = &fwd;
  auto rel = fwd.read("rel_pose_enc");
  const float scale = fwd.read("predicted_scale_factor")[0];
  std::vector<float> depth, depth_conf, points, points_conf;
  if (options_.dense_outputs) {
    depth = fwd.read("depth");
    depth_conf = fwd.read("depth_conf");
    points = fwd.read("world_points");
    points_conf = fwd.read("world_points_conf");
  }
  const size_t hw = size_t(geo_.height * geo_.width);
  std::vector<StreamFrame> out;
  for (int64_t i = chunks_done_ > 0 ? 1 : 0; i < n; ++i) {
    StreamFrame f;
    f.index = start_ + i;
    f.is_keyframe = schedule_.is_keyframe(f.index);
    f.reference = schedule_.reference(f.index);
    std::copy(rel.begin() + i * 9, rel.begin() + i * 9 + 9, f.rel_pose_enc.begin());
    f.scale = scale;
    compose_pose(f);
    if (options_.dense_outputs) {
      auto slice = [&](const std::vector<float>& v, size_t per) {
        return std::vector<float>(v.begin() + long(size_t(i) * per), v.begin() + long(size_t(i + 1) * per));
      };
      f.depth = slice(depth, hw);
      f.depth_conf = slice(depth_conf, hw);
      f.points = slice(points, 3 * hw);
      f.points_conf = slice(points_conf, hw);
    }
    f.gpu_ms = fwd.compiled().last_gpu_ms() / double(n);
    out.push_back(std::move(f));
  }
  ++chunks_done_;
  return out;
}

}  // namespace longstream::stream
