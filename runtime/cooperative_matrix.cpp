#include "runtime/cooperative_matrix.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "numeric/float16.hpp"
#include "runtime/command_list.hpp"
#include "runtime/device.hpp"
#include "runtime/memory.hpp"
#include "runtime/pipeline.hpp"

namespace longstream::vk {
namespace {

bool usable(const CooperativeMatrixShape& s) {
  auto side = [](uint32_t v) { return v >= 8 && v <= 32 && v % 8 == 0; };
  return s.api == "NV" && s.a == "f16" && s.b == "f16" && s.c == "f32" && s.result == "f32" && s.scope == "subgroup" &&
         side(s.m) && side(s.n) && side(s.k);
}

shaders::Address raw_address(VkDeviceAddress a) {
  return {static_cast<uint32_t>(a), static_cast<uint32_t>(a >> 32)};  // low word first, as the shader's uvec2
}

struct Case {
  uint32_t tiles_m, tiles_n, k_steps;
  bool b_col_major;
  float scale;
};

// |error| bound of one output of K f16 products accumulated in f32 (the products are exact
// in f32, so only the K additions round, each by at most 2^-24 of the partial sum).
double tolerance(uint32_t K, double sum_abs) { return 1e-6 + 4.0 * K * std::ldexp(sum_abs, -24); }

}  // namespace

std::optional<FragmentShape> usable_fragment_shape(const DeviceCaps& caps) {
  if (!caps.nv_cooperative_matrix) return std::nullopt;
  std::optional<FragmentShape> first;
  for (const auto& s : caps.cooperative_matrix_shapes) {
    if (!usable(s)) continue;
    if (s.m == 16 && s.n == 16 && s.k == 16) return FragmentShape{16, 16, 16};
    if (!first) first = FragmentShape{s.m, s.n, s.k};
  }
  return first;
}

FragmentShape emulated_fragment_shape() { return {16, 16, 16}; }

std::string real_fragments_problem(const DeviceCaps& caps) {
  if (!caps.nv_cooperative_matrix) return "lacks VK_NV_cooperative_matrix (with its cooperativeMatrix feature)";
  if (!caps.vulkan_memory_model) return "lacks vulkanMemoryModel, which cooperative-matrix modules declare";
  if (!caps.shader_float16 || !caps.storage_buffer_16bit) return "lacks shaderFloat16 or 16-bit storage buffers";
  if (!usable_fragment_shape(caps))
    return "lists no f16*f16+f32->f32 subgroup shape with sides from 8 to 32 in multiples of 8";
  switch (caps.cooperative_matrix_self_test) {
    case FragmentSelfTestState::Passed: return "";
    case FragmentSelfTestState::Failed:
      return "failed the cooperative-matrix self-test (" + caps.cooperative_matrix_self_test_detail + ")";
    case FragmentSelfTestState::NotRun: break;
  }
  return "has not run the cooperative-matrix self-test (a device runs it at creation unless coopmat is off)";
}

FragmentSelfTest run_fragment_self_test(const Device& device, bool emulated) {
  const DeviceCaps& caps = device.caps();
  FragmentSelfTest result;
  const std::optional<FragmentShape> real = usable_fragment_shape(caps);
  if (!emulated && !real) {
    result.detail = "no usable cooperative-matrix shape";
    return result;
  }
  const FragmentShape shape = emulated ? emulated_fragment_shape() : *real;
  const uint32_t lanes = caps.subgroup_size;
  const Case cases[] = {{2, 3, 3, true, 0.75f}, {1, 2, 2, false, 1.25f}};
  std::ostringstream detail;
  detail << shape.m << "x" << shape.n << "x" << shape.k << (emulated ? " emulated" : " NV") << ", subgroup " << lanes;
  try {
    using S = shaders::coopmat_selftest;
    PipelineLibrary pipelines(device);
    const PipelineKey key = pipeline_key<S>({.emu = emulated}, {.workgroup_size = lanes, .CM_M = shape.m, .CM_N = shape.n,
                                                                .CM_K = shape.k, .CM_SG = lanes},
                                            caps.subgroup_size_control ? lanes : 0, true);
    const VkPipeline pipeline = pipelines.get(key);
    MemoryPool memory(device, MemoryKind::Readback, 4ull << 20);
    std::mt19937 rng(13);
    std::uniform_real_distribution<float> dist(-1.0f, 1.0f);
    double worst = 0;
    for (const Case& c : cases) {
      const uint32_t M = shape.m * c.tiles_m, N = shape.n * c.tiles_n, K = shape.k * c.k_steps;
      std::vector<uint16_t> a(size_t(M) * K), b(size_t(K) * N);
      std::vector<float> acc(size_t(M) * N);
      for (auto& v : a) v = numeric::float_to_half(dist(rng));
      for (auto& v : b) v = numeric::float_to_half(dist(rng));
      for (auto& v : acc) v = dist(rng);
      Allocation ta = memory.allocate(a.size() * 2), tb = memory.allocate(b.size() * 2);
      Allocation tc = memory.allocate(acc.size() * 4), td = memory.allocate(acc.size() * 4);
      std::memcpy(ta.slice().mapped, a.data(), a.size() * 2);
      std::memcpy(tb.slice().mapped, b.data(), b.size() * 2);
      std::memcpy(tc.slice().mapped, acc.data(), acc.size() * 4);
      std::memset(td.slice().mapped, 0xff, acc.size() * 4);  // NaN: every output must be written
      const S::Push push{.a = raw_address(ta.slice().address), .b = raw_address(tb.slice().address),
                         .c = raw_address(tc.slice().address), .d = raw_address(td.slice().address),
                         .tiles_m = c.tiles_m, .tiles_n = c.tiles_n, .k_steps = c.k_steps,
                         .b_col_major = c.b_col_major ? 1u : 0u, .scale = c.scale};
      CommandList cmd(device);
      cmd.begin();
      cmd.dispatch(pipeline, pipelines.layout(), &push, sizeof(push), 1, 1, 1);
      cmd.end();
      cmd.submit_and_wait();
      std::vector<float> d(acc.size());
      std::memcpy(d.data(), td.slice().mapped, d.size() * 4);
      for (uint32_t m = 0; m < M; ++m)
        for (uint32_t n = 0; n < N; ++n) {
          double sum = acc[size_t(m) * N + n], sum_abs = std::abs(sum);
          for (uint32_t k = 0; k < K; ++k) {
            // b holds [N, K] when column-major (as W in x * W^T), else [K, N].
            const uint16_t bk = c.b_col_major ? b[size_t(n) * K + k] : b[size_t(k) * N + n];
            const double p = double(numeric::half_to_float(a[size_t(m) * K + k])) * numeric::half_to_float(bk);
            sum += p;
            sum_abs += std::abs(p);
          }
          const double expect = std::max(0.0, double(c.scale) * sum);
          const double err = std::abs(double(d[size_t(m) * N + n]) - expect);
          const double ratio = std::isfinite(err) ? err / (c.scale * tolerance(K, sum_abs)) : 1e30;
          worst = std::max(worst, ratio);
        }
    }
    result.max_error = worst;
    result.passed = worst < 1.0;
    detail << (result.passed ? ": passed" : ": FAILED") << " (worst error " << worst << " of the f32 bound)";
  } catch (const std::exception& e) {
    result.passed = false;
    detail << ": FAILED (" << e.what() << ")";
  }
  result.detail = detail.str();
  return result;
}

}  // namespace longstream::vk
