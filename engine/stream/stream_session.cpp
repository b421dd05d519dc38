#include "engine/stream/stream_session.hpp"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include "engine/model/aggregator.hpp"
#include "engine/model/dense_heads.hpp"
#include "engine/model/heads.hpp"
#include "graph/ops/attention.hpp"

namespace longstream::stream {

using graph::Shape;
using graph::Tensor;
namespace ops = graph::ops;

struct StreamSession::Recording {
  std::vector<std::unique_ptr<graph::DeviceTensor>> tables;
  Tensor images, agg_slot, agg_keys, pose_slot, pose_keys, pose_visible;
  std::map<std::string, Tensor> outputs;
  std::unique_ptr<graph::CompiledGraph> compiled;
};

namespace {

int64_t segment_frames(const SessionOptions& o) {
  if (o.refresh == 0) return o.max_cache_frames > 0 ? o.max_cache_frames : 64;
  return (o.refresh - 1) * o.keyframe_stride + 1;
}

// Ring frames after the anchor frame.
int64_t ring_frames(const SessionOptions& o) {
  int64_t seg = segment_frames(o) - 1;
  return std::max<int64_t>(1, o.attention == AttentionMode::Window ? std::min(seg, o.window + 1) : seg);
}

}  // namespace

StreamSession::StreamSession(vk::Context& ctx, const model::DeviceWeights& weights, int64_t height, int64_t width,
                             const SessionOptions& options)
    : FrameSession(ctx, weights, height, width, options) {
  const auto& cfg = weights.config();
  const int64_t P = geo_.tokens, C = cfg.embed_dim, D = 2 * C;
  const int64_t frames = ring_frames(options_);
  const uint64_t kv_bytes = graph::element_size(options_.kv_dtype);
  agg_ring_ = KvRingState(P, frames * P);
  pose_ring_ = KvRingState(1, frames);
  const bool int8 = options_.kv_dtype == graph::DType::I8;
  // A ring of `rows` rows of k | v for `heads` heads of `width` channels (and its scales).
  auto add_ring = [&](auto& rings, auto& scales, int64_t rows, int64_t width, int64_t heads, const std::string& name) {
    rings.push_back(std::make_unique<graph::DeviceTensor>(ctx, Shape{rows, 2 * width}, options_.kv_dtype, name,
                                                          graph::Int8Layout::Codes));
    rings.back()->zero(ctx);
    if (!int8) return;
    scales.push_back(
        std::make_unique<graph::DeviceTensor>(ctx, Shape{rows, 2 * heads}, graph::DType::F32, name + "_scales"));
    scales.back()->zero(ctx);
  };
  for (int l = 0; l < cfg.depth; ++l)
    add_ring(agg_rings_, agg_scales_, P + frames * P, C, cfg.num_heads, "kv_ring_" + std::to_string(l));
  for (int i = 0; i < cfg.rel_pose_iterations * cfg.rel_pose_trunk_depth; ++i)
    add_ring(pose_rings_, pose_scales_, 1 + frames, D, cfg.rel_pose_heads, "pose_ring_" + std::to_string(i));
  auto scales_of = [&](const auto& scales, size_t i, graph::Graph& g) {
    return int8 ? g.external(*scales[i]) : Tensor{};
  };

  auto build = [&](bool heads) {
    auto rec = std::make_unique<Recording>();
    graph::Graph g(ctx.device());
    model::GraphBuilder b(ctx, g, weights);
    model::FrameTables tables = model::make_frame_tables(b, geo_);
    rec->images = g.input("image", Shape{1, 3, height, width});
    const uint64_t table_bytes = (1 + 2 * ops::kMaxKeyRanges) * 4;
    rec->agg_slot = g.params("agg_slot", 8);
    rec->agg_keys = g.params("agg_keys", table_bytes);
    rec->pose_slot = g.params("pose_slot", 8);
    rec->pose_keys = g.params("pose_keys", table_bytes);
    rec->pose_visible = g.params("pose_visible", uint64_t(2 + frames) * 4);

    model::AggregatorPlan plan;
    plan.frames = 1;
    plan.keep_layers = cfg.dpt_layers;
    plan.keep_layers.push_back(cfg.depth - 1);
    plan.kv_source = [&](int layer, const Tensor& qkv) {
      Tensor ring = g.external(*agg_rings_[size_t(layer)]);
      if (qkv.numel() != P * 3 * C) throw std::logic_error("stream session: a global block's qkv is not one frame");
      Tensor v = ring;
      v.offset += uint64_t(C) * kv_bytes;
      const Tensor scales = scales_of(agg_scales_, size_t(layer), g);
      return model::KvSource{ring, v, 2 * C, P + frames * P, rec->agg_keys,
                             model::KvAppend{ring, rec->agg_slot, 2 * C, P, frames * P, scales}, scales};
    };
    model::AggregatorOutput agg = model::build_aggregator(b, geo_, tables, rec->images, plan);
    const Tensor& z = agg.layers.at(cfg.depth - 1);
    Tensor scale = model::build_scale_head(b, z, 1, P, geo_.patch_start - 1);
    model::PoseHeadPlan pose_plan{.frames = 1, .visible = rec->pose_visible, .visible_cols = 1 + frames};
    const int64_t Dp = z.shape.last();
    pose_plan.kv_source = [&](int it, int blk, const Tensor& qkv) {
      Tensor ring = g.external(*pose_rings_[size_t(it * cfg.rel_pose_trunk_depth + blk)]);
      if (qkv.numel() != 3 * Dp) throw std::logic_error("stream session: a pose block's qkv is not one token");
      Tensor v = ring;
      v.offset += uint64_t(Dp) * kv_bytes;
      const Tensor scales = scales_of(pose_scales_, size_t(it * cfg.rel_pose_trunk_depth + blk), g);
      return model::KvSource{ring, v, 2 * Dp, 1 + frames, rec->pose_keys,
                             model::KvAppend{ring, rec->pose_slot, 2 * Dp, 1, frames, scales}, scales};
    };
    Tensor pose = model::build_pose_head(b, z, P, scale, pose_plan);
    if (heads) {
      rec->outputs["rel_pose_enc"] = pose;
      rec->outputs["scale"] = scale;
      if (options_.dense_outputs) {
        model::DenseOutputs dense = model::build_dense_heads(b, geo_, agg, 1, scale);
        rec->outputs["depth"] = dense.depth;
        rec->outputs["depth_conf"] = dense.depth_conf;
        rec->outputs["points"] = dense.points;
        rec->outputs["points_conf"] = dense.points_conf;
      }
    }
    for (const auto& [name, t] : rec->outputs) g.output(t, name);
    rec->tables = std::move(b.tables());
    rec->compiled = std::make_unique<graph::CompiledGraph>(
        ctx, std::move(g), graph::ExecutorOptions{.timestamps = options_.timestamps, .pipelines_in_background = !heads});
    return rec;
  };
  // The frame recording first: its pipelines are made before the first frame. The
  // refresh's re-feed shares them (it is the same network less the heads); any it lacks
  // are made in the background and waited for at the first refresh.
  record_ = build(true);
  seed_ = build(false);
}

StreamSession::~StreamSession() = default;

const graph::CompiledGraph* StreamSession::frame_graph() const { return record_->compiled.get(); }

uint64_t StreamSession::device_bytes() const {
  return record_->compiled->activation_bytes() + seed_->compiled->activation_bytes() + kv_cache_bytes();
}

uint64_t StreamSession::kv_cache_bytes() const {
  uint64_t total = 0;
  for (const auto* tensors : {&agg_rings_, &pose_rings_, &agg_scales_, &pose_scales_})
    for (const auto& t : *tensors) total += t->bytes();
  return total;
}

void StreamSession::clear_caches() {
  agg_ring_.clear();
  pose_ring_.clear();
  segment_.clear();
}

void StreamSession::run_call(Recording& rec, std::span<const float> image, bool keyframe, int64_t local_ref) {
  auto& c = *rec.compiled;
  c.set_input(rec.images, image);
  // Aggregator: this frame's keys go to the anchor (empty cache) or the ring tail.
  auto [mode, tail] = agg_ring_.append(geo_.tokens);
  uint32_t slot[2] = {mode, tail};
  c.set_params(rec.agg_slot, slot, sizeof slot);
  auto keys = ops::key_table(agg_ring_.ranges());
  c.set_params(rec.agg_keys, keys.data(), keys.size() * 4);

  // Pose head: the official mask assumes cache slot m holds frame c - L + m.
  segment_.emplace_back(keyframe ? 1 : 0, int(local_ref));
  const int64_t cur = int64_t(segment_.size()) - 1, L = pose_ring_.tokens();
  int64_t prev_kf = -1;
  for (int64_t j = 0; j < cur; ++j)
    if (segment_[size_t(j)].first) prev_kf = j;
  auto visible = [&](int64_t j) {
    if (j < 0 || j > cur) return false;
    if (segment_[size_t(cur)].first) return prev_kf < 0 || j >= prev_kf;
    return j == segment_[size_t(cur)].second || segment_[size_t(j)].second == segment_[size_t(cur)].second;
  };
  std::vector<uint32_t> vis;
  for (int64_t m = 0; m < L; ++m) vis.push_back(visible(cur - L + m) ? 1 : 0);
  vis.push_back(1);  // the frame's own entry
  auto [pmode, ptail] = pose_ring_.append(1);
  uint32_t pslot[2] = {pmode, ptail};
  c.set_params(rec.pose_slot, pslot, sizeof pslot);
  auto pkeys = ops::key_table(pose_ring_.ranges());
  c.set_params(rec.pose_keys, pkeys.data(), pkeys.size() * 4);
  c.set_params(rec.pose_visible, vis.data(), vis.size() * 4);
  c.run();
  after_call();
}

void StreamSession::after_call() {
  if (options_.attention != AttentionMode::Window) return;
  const auto& cfg = weights_.config();
  // The official session counts P' = P - 1 tokens per frame (it omits the scale token).
  const int64_t Pp = geo_.tokens - (cfg.enable_scale_token ? 1 : 0), W = options_.window;
  agg_ring_.trim(W * Pp, Pp, (W - 1) * Pp);
  pose_ring_.trim(W, 1, W - 1);
}

std::vector<StreamFrame> StreamSession::push(std::span<const float> image) {
  const int64_t s = pushed_++;
  std::vector<StreamFrame> frames(1);
  StreamFrame& out = frames[0];
  out.index = s;
  out.is_keyframe = schedule_.is_keyframe(s);
  out.reference = schedule_.reference(s);
  const int64_t local = std::max<int64_t>(out.reference - segment_start_, 0);
  run_call(*record_, image, out.is_keyframe, local);
  const auto& c = *record_->compiled;
  auto rel = c.read(record_->outputs.at("rel_pose_enc"));
  std::copy(rel.begin(), rel.end(), out.rel_pose_enc.begin());
  out.scale = c.read(record_->outputs.at("scale"))[0];
  out.gpu_ms = c.last_gpu_ms();
  if (options_.dense_outputs) {
    out.depth = c.read(record_->outputs.at("depth"));
    out.depth_conf = c.read(record_->outputs.at("depth_conf"));
    out.points = c.read(record_->outputs.at("points"));
    out.points_conf = c.read(record_->outputs.at("points_conf"));
  }
  compose_pose(out);

  if (s > 0 && out.is_keyframe) {
    ++keyframes_seen_;
    if (options_.refresh >= 2 && keyframes_seen_ % (options_.refresh - 1) == 0) {
      // Refresh: a new segment starts at this keyframe, seeded by feeding it again.
      clear_caches();
      segment_start_ = s;
      run_call(*seed_, image, true, 0);
      out.gpu_ms += seed_->compiled->last_gpu_ms();
    }
  }
  return frames;
}

}  // namespace longstream::stream
