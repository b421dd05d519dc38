#pragma once
// Every tensor of the LongStream state dict for a given ModelConfig: official key
// names (`longstream.` prefix), shapes, what kind of parameter each is, and whether
// inference reads it. The order is the order of the official state dict.
//
//   for (const WeightSpec& w : weight_manifest(cfg)) ... w.name, w.shape, w.used
#include <cstdint>
#include <string>
#include <vector>

#include "engine/weights/model_config.hpp"

namespace longstream::weights {

enum class WeightKind {
  Linear,           // [out, in]
  Conv,             // [out, in, kh, kw]
  ConvTranspose,    // [in, out, kh, kw]
  Bias,
  LayerNormWeight,
  LayerNormBias,
  LayerScale,       // ls1/ls2 gamma
  Token,            // learned tokens and tables (cls/register/scale tokens, pos_embed, ...)
};

const char* weight_kind_name(WeightKind kind);

struct WeightSpec {
  std::string name;             // e.g. "longstream.aggregator.frame_blocks.0.attn.qkv.weight"
  std::vector<int64_t> shape;
  WeightKind kind = WeightKind::Linear;
  bool used = true;             // false: stored in the checkpoint but never read
  // A linear or conv matrix that int8 weights quantise (--weights-dtype int8). The
  // embeddings (patch and pose) and the heads' last layers stay f32 with the vectors:
  // they are small, and their errors reach the outputs undamped (docs/numerics.md).
  bool int8 = false;
  int64_t numel() const;
};

inline constexpr const char* kWeightPrefix = "longstream.";

// Throws ConfigError if the config uses a switch the engine does not implement.
std::vector<WeightSpec> weight_manifest(const ModelConfig& config);
int64_t parameter_count(const std::vector<WeightSpec>& manifest);

}  // namespace longstream::weights
