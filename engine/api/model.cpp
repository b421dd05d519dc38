// longstream::Model (longstream/model.hpp): a weight file or random weights uploaded with
// the loader `longstream run` uses (engine/model/weight_source.hpp).
#include "engine/api/api_state.hpp"
#include "engine/model/weight_source.hpp"

namespace longstream {

Model::Model(std::shared_ptr<State> state) : state_(std::move(state)) {
  if (!state_) throw InvalidArgument("model: no model state");
}

Model Model::load(const Device& device, const ModelOptions& options) {
  if (options.path.empty() == options.random_config.empty())
    throw InvalidArgument(options.path.empty() ? "model: give a weight file (path) or random weights (random_config)"
                                               : "model: give a weight file (path) or random weights "
                                                 "(random_config), not both");
  vk::Context& ctx = device.state()->ctx;
  const bool f16 = options.weights == Precision::F16;
  try {
    if (f16) ctx.device().require_fp16("f16 weights", "Precision::F32");
    model::WeightSource source{options.path, options.random_config, options.seed};
    model::LoadedWeights loaded = model::load_weights(ctx, source, f16 ? graph::DType::F16 : graph::DType::F32);
    auto state = std::make_shared<State>(State{device, std::move(loaded.weights), ""});
    state->description = options.path.empty()
                             ? loaded.description
                             : options.path + " (" + std::to_string(state->weights->summary().tensors) + " tensors)";
    return Model(std::move(state));
  } catch (...) {
    api::rethrow_translated("model");
  }
}

std::string Model::description() const { return state_->description; }

const Device& Model::device() const { return state_->device; }

}  // namespace longstream
