// Attention throughput of the aggregator's cached-frame attention at 518x154: 407 queries
// (one frame of 37x11 patches) over 407*K keys (K frames of a KV cache, read through a
// key table over the whole cache), 16 heads, head dim 64, no mask; for every kernel, with
// f32 K/V, with an f16 K/V cache (--kv-dtype f16) and with an int8 one (--kv-dtype int8:
// codes and per row and head scales); lanes also in its noint64 variant
// (the kernel for devices without shaderInt64).
// GFLOP/s counts 4 * Nq * Nk * C (the QK^T and PV products, C = heads * head_dim).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "benchmarks/perf_cases.hpp"
#include "graph/ops/attention.hpp"

namespace longstream::bench {

void attention_cases(PerfRunner& runner) {
  std::printf("attention, 407 queries x 407*K keys, 16 heads, head dim 64 (key table over the cache):\n");
  const int64_t queries = 407, heads = 16, head_dim = 64, width = heads * head_dim;
  for (int64_t frames : {1, 10, 48}) {
    const int64_t keys = queries * frames;
    // A fixed pattern of small values: scores stay moderate, the softmax rescales now and then.
    std::vector<float> pattern(size_t(keys * width));
    for (size_t i = 0; i < pattern.size(); ++i) pattern[i] = float(int((i * 2654435761u) % 1999) - 999) * 1e-3f;
    for (graph::DType kv_dtype : {graph::DType::F32, graph::DType::F16, graph::DType::I8}) {
      if (kv_dtype == graph::DType::F16 && !runner.ctx().device().fp16_unavailable().empty()) {
        std::printf("  f16 K/V K=%ld: skipped (%s)\n", long(frames), runner.ctx().device().fp16_unavailable().c_str());
        continue;
      }
      const bool int8 = kv_dtype == graph::DType::I8;
      if (int8 && !runner.ctx().device().caps().storage_buffer_8bit) {
        std::printf("  int8 K/V K=%ld: skipped (no storageBuffer8BitAccess)\n", long(frames));
        continue;
      }
      graph::DeviceTensor k(runner.ctx(), graph::Shape{keys, width}, kv_dtype, "k", graph::Int8Layout::Codes);
      graph::DeviceTensor v(runner.ctx(), graph::Shape{keys, width}, kv_dtype, "v", graph::Int8Layout::Codes);
      // Int8: the pattern as codes (x 125, within +-125) at one scale per row and head.
      std::vector<float> codes(pattern.size());
      for (size_t i = 0; i < codes.size(); ++i) codes[i] = std::nearbyint(pattern[i] * 125.0f);
      k.upload(runner.ctx(), int8 ? codes : pattern);
      v.upload(runner.ctx(), int8 ? codes : pattern);
      graph::DeviceTensor scales(runner.ctx(), graph::Shape{keys, 2 * heads}, graph::DType::F32, "scales");
      if (int8) scales.upload(runner.ctx(), std::vector<float>(size_t(keys * 2 * heads), 1.0f / 125.0f));
      const std::pair<const char*, const char*> variants[] = {{"lanes", "attention=lanes"},
                                                              {"lanes-noint64", "attention=lanes,int64=off"},
                                                              {"simple", "attention=simple"},
                                                              {"tiled", "attention=tiled"},
                                                              {"tiled-nosubgroups", "attention=tiled-nosubgroups"},
                                                              {"flash-emulated", "attention=flash-emulated"}};
      for (const auto& [variant, overrides] : variants) {
        if (std::string(variant) == "flash-emulated" && !runner.ctx().device().fp16_unavailable().empty()) {
          std::printf("  flash-emulated: skipped (%s)\n", runner.ctx().device().fp16_unavailable().c_str());
          continue;
        }
        vk::ScopedKernelPolicy kernels(runner.ctx().device(), overrides);
        char label[160];
        std::snprintf(label, sizeof label, "%s %s K/V K=%ld (%ld keys)", variant, graph::dtype_name(kv_dtype),
                      long(frames), long(keys));
        // One timed run for the long cases on slow devices is enough: each is seconds.
        runner.measure(
            label,
            [&](graph::Graph& g) {
              graph::ops::AttentionArgs a;
              a.q = g.input("q", graph::Shape{queries, width});
              a.k = g.external(k);
              a.v = g.external(v);
              a.queries = queries;
              a.heads = heads;
              a.head_dim = head_dim;
              a.kv_rows = keys;
              a.key_table = g.constant_u32("keys", graph::ops::key_table({{0u, uint32_t(keys)}}));
              if (int8) {  // the session's layout: k scales, then v scales, per row
                a.k_scale = a.v_scale = g.external(scales);
                a.v_scale.offset += uint64_t(heads) * 4;
                a.scale_ld = 2 * heads;
              }
              graph::ops::attention(g, a);
            },
            frames > 1 ? 1 : 0);
      }
    }
  }
}

}  // namespace longstream::bench
