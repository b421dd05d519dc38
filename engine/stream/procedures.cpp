#include "engine/stream/procedures.hpp"

#include <stdexcept>

#include "engine/model/batch_forward.hpp"
#include "engine/pose/pose_chain.hpp"
#include "engine/stream/frame_session.hpp"

namespace longstream::stream {

const std::vector<std::string>& procedure_names() {
  static const std::vector<std::string> names = {"full", "batch_refresh", "stream_causal", "stream_window"};
  return names;
}

namespace {

void append(ProcedureOutputs& out, const StreamFrame& f, bool dense) {
  auto push = [&](const std::string& k, const auto& v) { out[k].insert(out[k].end(), v.begin(), v.end()); };
  push("rel_pose_enc", f.rel_pose_enc);
  push("abs_pose_enc", f.abs_pose_enc);
  push("extrinsics_w2c", f.w2c.as_3x4());
  push("intrinsics", f.intrinsics.as_3x3());
  out["predicted_scale_factor"] = {f.scale};
  if (dense) {
    push("depth", f.depth);
    push("depth_conf", f.depth_conf);
    push("world_points", f.points);
    push("world_points_conf", f.points_conf);
  }
}

}  // namespace

ProcedureOutputs run_procedure(vk::Context& ctx, const model::DeviceWeights& weights, const std::string& procedure,
                               std::span<const float> images, int64_t S, int64_t H, int64_t W,
                               const ProcedureSettings& s) {
  const size_t frame = size_t(3 * H * W);
  if (images.size() != frame * size_t(S)) throw std::invalid_argument("images do not match [S, 3, H, W]");
  ProcedureOutputs out;
  SessionOptions o;
  o.keyframe_stride = s.keyframe_stride;
  o.refresh = s.refresh;
  o.window = s.window;
  o.dense_outputs = s.dense_outputs;
  o.kv_dtype = s.kv_dtype;
  auto frame_at = [&](int64_t i) { return images.subspan(size_t(i) * frame, frame); };
  if (procedure == "full") {
    if (int64_t(s.is_keyframe.size()) != S || int64_t(s.keyframe_indices.size()) != S)
      throw std::invalid_argument("full: the keyframe schedule must have one entry per frame");
    model::BatchForward fwd(ctx, weights, S, H, W, {.dense_outputs = s.dense_outputs});
    fwd.run(images, s.is_keyframe, s.keyframe_indices);
    out["rel_pose_enc"] = fwd.read("rel_pose_enc");
    out["predicted_scale_factor"] = fwd.read("predicted_scale_factor");
    if (s.dense_outputs)
      for (const char* k : {"depth", "depth_conf", "world_points", "world_points_conf"}) out[k] = fwd.read(k);
    pose::PoseChain chain;
    for (int64_t i = 0; i < S; ++i) {
      pose::PoseEncoding rel;
      std::copy(out["rel_pose_enc"].begin() + i * 9, out["rel_pose_enc"].begin() + i * 9 + 9, rel.begin());
      auto abs = chain.add(rel, s.keyframe_indices[size_t(i)]);
      auto e = pose::extrinsics_from_encoding(abs).as_3x4();
      auto k = pose::intrinsics_from_encoding(abs, int(H), int(W)).as_3x3();
      out["abs_pose_enc"].insert(out["abs_pose_enc"].end(), abs.begin(), abs.end());
      out["extrinsics_w2c"].insert(out["extrinsics_w2c"].end(), e.begin(), e.end());
      out["intrinsics"].insert(out["intrinsics"].end(), k.begin(), k.end());
    }
  } else {
    if (procedure == "batch_refresh") o.mode = SessionMode::BatchRefresh;
    else if (procedure == "stream_causal" || procedure == "stream_window") o.mode = SessionMode::Streaming;
    else throw std::invalid_argument("unknown procedure '" + procedure + "'");
    o.attention = procedure == "stream_window" ? AttentionMode::Window : AttentionMode::Causal;
    auto session = make_session(ctx, weights, H, W, o);
    for (int64_t i = 0; i < S; ++i)
      for (const auto& f : session->push(frame_at(i))) append(out, f, s.dense_outputs);
    for (const auto& f : session->finish()) append(out, f, s.dense_outputs);
  }
  return out;
}

}  // namespace longstream::stream
