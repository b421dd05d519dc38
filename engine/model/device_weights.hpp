#pragma once
// The network's weights on the device, uploaded once. Matrices (linear and conv) are
// stored in the chosen dtype (f32, f16, or int8 with per-row scales for those the manifest
// marks, WeightSpec::int8); vectors (biases, norms, LayerScale, tokens)
// stay f32. Conv weights are reordered on upload to the layout the GEMM reads:
// Conv2d [Cout, Cin, kh, kw] -> [Cout, kh, kw, Cin]; ConvTranspose (kernel = stride)
// [Cin, Cout, s, s] -> [s*s*Cout, Cin]. Keys are the official names without the
// `longstream.` prefix.
#include <functional>
#include <map>
#include <memory>
#include <string>

#include "engine/weights/model_config.hpp"
#include "engine/weights/weight_manifest.hpp"
#include "graph/device_tensor.hpp"
#include "runtime/context.hpp"

namespace longstream::weights {
class WeightSet;
}

namespace longstream::model {

struct WeightLoadSummary {
  size_t tensors = 0;
  int64_t parameters = 0;
  uint64_t device_bytes = 0;
  std::string dtype;  // "f32", "f16 matrices, f32 vectors" or "int8 matrices ..."
  std::string line(const std::string& device_name) const;
};

class DeviceWeights {
 public:
  // From a bound weight file.
  DeviceWeights(vk::Context& ctx, const weights::WeightSet& set, graph::DType matrix_dtype);
  // Deterministic random weights of the configuration (benchmarks).
  DeviceWeights(vk::Context& ctx, const weights::ModelConfig& config, graph::DType matrix_dtype, uint64_t seed);

  const weights::ModelConfig& config() const { return config_; }
  // `name` without the `longstream.` prefix, e.g. "aggregator.frame_blocks.0.attn.qkv.weight".
  const graph::DeviceTensor& get(const std::string& name) const;
  bool has(const std::string& name) const { return tensors_.count(name) != 0; }
  // Host copy of a small vector (tokens, pos_embed), kept for host-side tables.
  const std::vector<float>& host(const std::string& name) const;
  const WeightLoadSummary& summary() const { return summary_; }

 private:
  // The row scales a weight file stores for an int8 weight (empty: none stored).
  using StoredScales = std::function<std::vector<float>(const weights::WeightSpec&)>;
  void load(vk::Context& ctx, const std::vector<weights::WeightSpec>& manifest,
            const std::function<void(const weights::WeightSpec&, std::vector<float>&)>& source, graph::DType dtype,
            const StoredScales& stored_scales = {});
  weights::ModelConfig config_;
  std::map<std::string, std::unique_ptr<graph::DeviceTensor>> tensors_;
  std::map<std::string, std::vector<float>> host_;
  WeightLoadSummary summary_;
};

}  // namespace longstream::model
