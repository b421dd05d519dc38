#pragma once
// Golden tensors of the `tiny` case for the reference-op and table tests.
#include <deque>
#include <string>
#include <vector>

#include "tests/reference/block_reference.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {

// longstream.<name> from tiny_weights.safetensors.
inline std::vector<float> tiny_weight(const std::string& name) {
  return golden_file("tiny_weights.safetensors").to_f32("longstream." + name);
}
// trace/<name> from tiny_io.safetensors (frame 0 of the `full/` run).
inline std::vector<float> tiny_trace(const std::string& name) {
  return golden_file("tiny_io.safetensors").to_f32("trace/" + name);
}

// Holds the tensors a reference block's views point into.
struct BlockWeightStore {
  std::deque<std::vector<float>> tensors;  // deque: growing never moves the buffers
  reference::View load(const std::string& name) {
    tensors.push_back(tiny_weight(name));
    return tensors.back();
  }
};

// Weights of a pre-norm transformer block stored under `prefix` (e.g.
// "aggregator.frame_blocks.0."); QK-norm weights when `qk_norm`.
inline reference::TransformerBlockWeights load_block(BlockWeightStore& store,
                                                     const std::string& prefix, bool qk_norm) {
  reference::TransformerBlockWeights w;
  w.norm1_weight = store.load(prefix + "norm1.weight");
  w.norm1_bias = store.load(prefix + "norm1.bias");
  w.qkv_weight = store.load(prefix + "attn.qkv.weight");
  w.qkv_bias = store.load(prefix + "attn.qkv.bias");
  if (qk_norm) {
    w.q_norm_weight = store.load(prefix + "attn.q_norm.weight");
    w.q_norm_bias = store.load(prefix + "attn.q_norm.bias");
    w.k_norm_weight = store.load(prefix + "attn.k_norm.weight");
    w.k_norm_bias = store.load(prefix + "attn.k_norm.bias");
  }
  w.proj_weight = store.load(prefix + "attn.proj.weight");
  w.proj_bias = store.load(prefix + "attn.proj.bias");
  w.ls1_gamma = store.load(prefix + "ls1.gamma");
  w.norm2_weight = store.load(prefix + "norm2.weight");
  w.norm2_bias = store.load(prefix + "norm2.bias");
  w.fc1_weight = store.load(prefix + "mlp.fc1.weight");
  w.fc1_bias = store.load(prefix + "mlp.fc1.bias");
  w.fc2_weight = store.load(prefix + "mlp.fc2.weight");
  w.fc2_bias = store.load(prefix + "mlp.fc2.bias");
  w.ls2_gamma = store.load(prefix + "ls2.gamma");
  return w;
}

}  // namespace longstream::testing
