#include "benchmarks/perf_cases.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "graph/ops/conv.hpp"
#include "graph/ops/layer_norm_linear.hpp"
#include "graph/ops/linear.hpp"
#include "graph/ops/ring_write.hpp"
#include "graph/ops/rope.hpp"

namespace longstream::bench {

namespace {
double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}
}  // namespace

bool PerfRunner::selected(const std::string& label) const {
  if (filter_.empty()) return true;
  for (size_t at = 0; at <= filter_.size();) {
    const size_t end = std::min(filter_.find(',', at), filter_.size());
    const std::string part = filter_.substr(at, end - at);
    if (!part.empty() && label.find(part) != std::string::npos) return true;
    at = end + 1;
  }
  return false;
}

void PerfRunner::measure(const std::string& label, const std::function<void(graph::Graph&)>& build, int reps) {
  if (!selected(label)) return;
  graph::Graph g(ctx_.device());
  build(g);
  double flops = 0, bytes = 0;
  for (const auto& n : g.nodes()) {
    flops += n.flops;
    bytes += n.bytes_moved;
  }
  graph::CompiledGraph compiled(ctx_, std::move(g), {.timestamps = true});
  // The process's CPU time too (every driver thread's): on a shared machine's CPU device it
  // is what a run costs, whatever else the cores were doing meanwhile.
  double best = 1e30, best_cpu = 1e30;
  for (int r = 0; r < (reps > 0 ? reps : reps_); ++r) {
    auto t0 = std::chrono::steady_clock::now();
    const double c0 = process_cpu_ms();
    compiled.run();
    best_cpu = std::min(best_cpu, process_cpu_ms() - c0);
    double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    double gpu = compiled.last_gpu_ms() > 0 ? compiled.last_gpu_ms() : wall;
    best = std::min(best, gpu);
  }
  std::printf("  %-48s %10.3f ms  %8.2f GFLOP/s  %8.2f GB/s  (CPU %.1f ms: %.2f GFLOP per CPU-second)\n", label.c_str(), best,
              flops / (best * 1e6), bytes / (best * 1e6), best_cpu, flops / (best_cpu * 1e6));
  std::fflush(stdout);
}

namespace {

// Weights persist across measurements of one case.
struct Weights {
  std::vector<std::unique_ptr<graph::DeviceTensor>> tensors;
  graph::DeviceTensor& make(vk::Context& ctx, graph::Shape s, graph::DType t) {
    tensors.push_back(std::make_unique<graph::DeviceTensor>(ctx, s, t, "w"));
    tensors.back()->zero(ctx);
    return *tensors.back();
  }
};

// Why a weight dtype cannot run here ("" where it can).
std::string weight_dtype_unavailable(const vk::Device& device, graph::DType dtype) {
  if (dtype == graph::DType::F16) return device.fp16_unavailable();
  if (dtype == graph::DType::I8 && !device.caps().storage_buffer_8bit) return "no storageBuffer8BitAccess";
  return "";
}

constexpr graph::DType kWeightDtypes[] = {graph::DType::F32, graph::DType::F16, graph::DType::I8};

}  // namespace

void gemm_cases(PerfRunner& runner) {
  std::printf("linear (y = x W^T + b), per GEMM strategy and weight dtype:\n");
  struct Case {
    int64_t M, N, K;
    const char* what;
  };
  const Case cases[] = {{1024, 1024, 1024, "1024^3"},
                        {407, 4096, 1024, "ViT/aggregator fc1 at 518x154"},
                        {407, 1024, 4096, "fc2"},
                        {407, 3072, 1024, "qkv"}};
  // The noint64 rows are the register-blocked kernels' variants for devices without
  // shaderInt64 (uvec2 loads), timed here too; they need no device support themselves.
  const std::pair<const char*, const char*> strategies[] = {
      {"regblock", "gemm=regblock"},
      {"regblock-texel", "gemm=regblock-texel"},
      {"regblock-noint64", "gemm=regblock,int64=off"},
      {"regblock-nosubgroups", "gemm=regblock-nosubgroups"},
      {"regblock-nosubgroups-noint64", "gemm=regblock-nosubgroups,int64=off"},
      {"tiled", "gemm=tiled"},
      {"coopmat", "gemm=coopmat"},                    // tensor cores, where the device has them
      {"coopmat-emulated", "gemm=coopmat-emulated"}};  // the same kernel on emulated fragments
  for (const auto& [strategy, overrides] : strategies) {
    std::optional<vk::ScopedKernelPolicy> kernels;
    try {
      kernels.emplace(runner.ctx().device(), overrides);
    } catch (const vk::KernelPolicyError& e) {
      std::printf("  %s: skipped (%s)\n", strategy, e.what());
      continue;
    }
    for (auto dtype : kWeightDtypes) {
      if (const std::string why = weight_dtype_unavailable(runner.ctx().device(), dtype); !why.empty()) {
        std::printf("  %s %s: skipped (%s)\n", strategy, graph::dtype_name(dtype), why.c_str());
        continue;
      }
      for (const auto& c : cases) {
        Weights w;
        auto& wt = w.make(runner.ctx(), graph::Shape{c.N, c.K}, dtype);
        auto& bt = w.make(runner.ctx(), graph::Shape{c.N}, graph::DType::F32);
        char label[160];
        std::snprintf(label, sizeof label, "%s %s %ldx%ldx%ld (%s)", strategy, graph::dtype_name(dtype), long(c.M),
                      long(c.N), long(c.K), c.what);
        runner.measure(label, [&](graph::Graph& g) {
          auto x = g.input("x", graph::Shape{c.M, c.K});
          graph::ops::linear(g, x, g.external(wt), g.external(bt));
        });
      }
    }
  }
}

void layer_norm_linear_cases(PerfRunner& runner) {
  std::printf("LayerNorm then linear (a block's norm1 -> qkv, norm2 -> fc1), separate passes vs fused (fuse-ln):\n");
  struct Case {
    int64_t M, N, K;
    const char* what;
  };
  const Case cases[] = {{413, 3072, 1024, "norm1 -> qkv at 518x154"}, {413, 4096, 1024, "norm2 -> fc1 at 518x154"}};
  const std::pair<const char*, const char*> strategies[] = {
      {"regblock", "gemm=regblock"}, {"tiled", "gemm=tiled"}, {"coopmat", "gemm=coopmat"}};
  // Fused and separate side by side for each shape (a shared machine's load drifts).
  for (const auto& [strategy, family] : strategies) {
    if (std::string e = [&]() -> std::string {
          try {
            vk::ScopedKernelPolicy probe(runner.ctx().device(), family);
          } catch (const vk::KernelPolicyError& e) {
            return e.what();
          }
          return "";
        }();
        !e.empty()) {
      std::printf("  %s: skipped (%s)\n", strategy, e.c_str());
      continue;
    }
    for (auto dtype : kWeightDtypes) {
      if (!weight_dtype_unavailable(runner.ctx().device(), dtype).empty()) continue;
      for (const auto& c : cases) {
        Weights w;
        auto& wt = w.make(runner.ctx(), graph::Shape{c.N, c.K}, dtype);
        auto& bt = w.make(runner.ctx(), graph::Shape{c.N}, graph::DType::F32);
        auto& gt = w.make(runner.ctx(), graph::Shape{c.K}, graph::DType::F32);
        auto& btn = w.make(runner.ctx(), graph::Shape{c.K}, graph::DType::F32);
        for (const char* fuse : {"off", "on"}) {
          vk::ScopedKernelPolicy kernels(runner.ctx().device(), std::string(family) + ",fuse-ln=" + fuse);
          char label[160];
          std::snprintf(label, sizeof label, "%s fuse-ln=%s %s %ldx%ldx%ld (%s)", strategy, fuse,
                        graph::dtype_name(dtype), long(c.M), long(c.N), long(c.K), c.what);
          runner.measure(label, [&](graph::Graph& g) {
            auto x = g.input("x", graph::Shape{c.M, c.K});
            graph::ops::layer_norm_linear(g, x, {g.external(gt), g.external(btn), 1e-6f}, g.external(wt), g.external(bt));
          });
        }
      }
    }
  }
}

void qkv_ring_cases(PerfRunner& runner) {
  std::printf("QK-norm + RoPE and the K/V cache append of a streamed global block, separate passes vs fused (fuse-qkv):\n");
  struct Case {
    int64_t tokens, heads, head_dim;
    const char* what;
  };
  const Case cases[] = {{413, 16, 64, "released at 518x154"}, {26, 4, 16, "tiny at 56x70"}};
  for (const auto& c : cases)
    for (auto ring_dtype : {graph::DType::F32, graph::DType::F16})
      for (const bool fused : {false, true}) {
        if (ring_dtype == graph::DType::F16 && !runner.ctx().device().fp16_unavailable().empty()) continue;
        const int64_t C = c.heads * c.head_dim, frames = 8, pos = 38;
        Weights w;
        auto& ring = w.make(runner.ctx(), graph::Shape{c.tokens * (1 + frames), 2 * C}, ring_dtype);
        auto& affine = w.make(runner.ctx(), graph::Shape{c.head_dim}, graph::DType::F32);
        auto& table = w.make(runner.ctx(), graph::Shape{pos, c.head_dim / 4}, graph::DType::F32);
        char label[160];
        std::snprintf(label, sizeof label, "qkv-ring %s %s ring (%s, %ld tokens)", fused ? "fused" : "separate",
                      graph::dtype_name(ring_dtype), c.what, long(c.tokens));
        runner.measure(label, [&](graph::Graph& g) {
          auto qkv = g.input("qkv", graph::Shape{c.tokens, 3 * C});
          auto slot = g.params("slot", 8);
          graph::ops::QkNormRopeArgs a{.qkv = qkv, .tokens = c.tokens, .heads = c.heads, .head_dim = c.head_dim, .norm = true,
                                       .q_gamma = g.external(affine), .q_beta = g.external(affine),
                                       .k_gamma = g.external(affine), .k_beta = g.external(affine), .rope = true,
                                       .positions = g.constant_u32("pos", std::vector<uint32_t>(size_t(2 * c.tokens), 1)),
                                       .position_period = c.tokens, .cos_table = g.external(table), .sin_table = g.external(table)};
          if (fused) {
            a.ring = g.external(ring);
            a.slot = slot;
            a.ring_ld = 2 * C;
            a.anchor_rows = c.tokens;
            a.ring_rows = frames * c.tokens;
          }
          graph::ops::qk_norm_rope(g, a);
          if (!fused) {
            graph::Tensor k = qkv;
            k.offset += uint64_t(C) * 4;
            graph::ops::ring_write(g, {.src = k, .rows = c.tokens, .cols = 2 * C, .src_ld = 3 * C, .ring = g.external(ring),
                                       .ring_ld = 2 * C, .anchor_rows = c.tokens, .ring_rows = frames * c.tokens, .slot = slot});
          }
        });
      }
}

void conv_cases(PerfRunner& runner) {
  std::printf("DPT convolutions at 518x154 (h x w = 11 x 37 patches, features 256):\n");
  struct Case {
    int64_t H, W, cin, cout, k, stride;
    const char* what;
  };
  const Case cases[] = {{88, 296, 256, 256, 3, 1, "refinenet1 RCU conv 3x3 at 8h x 8w"},
                        {88, 296, 256, 128, 3, 1, "output_conv1 3x3 256->128"},
                        {154, 518, 128, 32, 3, 1, "output_conv2.0 3x3 at H x W"},
                        {44, 148, 256, 256, 3, 1, "layer1_rn 3x3 at 4h x 4w"},
                        {11, 37, 1024, 1024, 3, 2, "resize_layers.3 3x3 stride 2"},
                        {11, 37, 2048, 1024, 1, 1, "projects.3 1x1"}};
  for (const auto& c : cases) {
    Weights w;
    auto& wt = w.make(runner.ctx(), graph::Shape{c.cout, c.k, c.k, c.cin}, graph::DType::F32);
    auto& bt = w.make(runner.ctx(), graph::Shape{c.cout}, graph::DType::F32);
    char label[160];
    std::snprintf(label, sizeof label, "%s", c.what);
    runner.measure(label, [&](graph::Graph& g) {
      auto x = g.input("x", graph::Shape{c.H, c.W, c.cin});
      graph::ops::conv2d(g, x, g.external(wt), g.external(bt), {.stride = c.stride, .pad = c.k / 2});
    });
  }
}

}  // namespace longstream::bench
