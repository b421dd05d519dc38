#include "engine/model/batch_forward.hpp"

#include <stdexcept>

#include "engine/model/aggregator.hpp"
#include "engine/model/dense_heads.hpp"
#include "engine/model/heads.hpp"

namespace longstream::model {

using graph::Shape;
using graph::Tensor;

BatchForward::BatchForward(vk::Context& ctx, const DeviceWeights& weights, int64_t frames, int64_t height,
                           int64_t width, BatchForwardOptions options)
    : geo_(FrameGeometry::of(weights.config(), height, width)), frames_(frames) {
  const auto& cfg = weights.config();
  graph::Graph g(ctx.device());
  GraphBuilder b(ctx, g, weights);
  FrameTables tables = make_frame_tables(b, geo_);
  images_ = g.input("images", Shape{frames, 3, height, width});
  visible_ = g.params("pose_visible", uint64_t(frames * frames) * 4);

  AggregatorPlan plan;
  plan.frames = frames;
  plan.global_mask = options.mask;
  plan.window = options.window;
  const int last = cfg.depth - 1;
  plan.keep_layers = cfg.dpt_layers;
  plan.keep_layers.push_back(last);
  AggregatorOutput agg = build_aggregator(b, geo_, tables, images_, plan);
  for (const auto& [layer, z] : agg.layers) {
    char name[32];
    std::snprintf(name, sizeof name, "aggregator_layer%02d_out", layer);
    b.trace(name, z);
  }
  const Tensor& z = agg.layers.at(last);
  Tensor scale = build_scale_head(b, z, frames, geo_.tokens, geo_.patch_start - 1);
  PoseHeadPlan pose_plan{.frames = frames, .visible = visible_};
  Tensor pose = build_pose_head(b, z, geo_.tokens, scale, pose_plan);
  outputs_["rel_pose_enc"] = pose;
  outputs_["predicted_scale_factor"] = scale;
  if (options.dense_outputs) {
    DenseOutputs dense = build_dense_heads(b, geo_, agg, frames, scale, options.traces);
    outputs_["depth"] = dense.depth;
    outputs_["depth_conf"] = dense.depth_conf;
    outputs_["world_points"] = dense.points;
    outputs_["world_points_conf"] = dense.points_conf;
  }
  if (options.traces)
    for (const auto& [name, t] : b.traced()) outputs_["trace/" + name] = t;
  for (const auto& [name, t] : outputs_) g.output(t, name);
  tables_ = std::move(b.tables());
  compiled_ = std::make_unique<graph::CompiledGraph>(ctx, std::move(g), graph::ExecutorOptions{options.timestamps});
}

void BatchForward::run(std::span<const float> images, const std::vector<int>& is_keyframe,
                       const std::vector<int>& local_ref) {
  if (int64_t(is_keyframe.size()) != frames_ || int64_t(local_ref.size()) != frames_)
    throw std::invalid_argument("keyframe schedule does not match the call's frame count");
  compiled_->set_input(images_, images);
  auto vis = pose_visibility(is_keyframe, local_ref);
  compiled_->set_params(visible_, vis.data(), vis.size() * 4);
  compiled_->run();
}

std::vector<float> BatchForward::read(const std::string& name) const {
  auto it = outputs_.find(name);
  if (it == outputs_.end()) throw std::out_of_range("no forward output named '" + name + "'");
  return compiled_->read(it->second);
}

bool BatchForward::has(const std::string& name) const { return outputs_.count(name) != 0; }

}  // namespace longstream::model
