#include "runtime/fragment_self_test.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <sstream>
#include <vector>

#include "numeric/float16.hpp"
#include "runtime/command_list.hpp"
#include "runtime/cooperative_matrix.hpp"
#include "runtime/device.hpp"
#include "runtime/memory.hpp"
#include "runtime/pipeline.hpp"
#include "shaders/shader_interface.hpp"

namespace longstream::vk {
namespace {

using S = shaders::coopmat_selftest;

shaders::Address raw_address(VkDeviceAddress a) {
  return {static_cast<uint32_t>(a), static_cast<uint32_t>(a >> 32)};  // low word first, as the shader's uvec2
}

struct Case {
  uint32_t tiles_m, tiles_n, k_steps;
  bool b_col_major;
  float scale;
  bool attention = false;  // tiles_n is then keys / CM_N, k_steps the head dimension / CM_K
};

// |error| bound of one output of K f16 products accumulated in f32 (the products are exact
// in f32, so only the K additions round, each by at most 2^-24 of the partial sum).
double tolerance(uint32_t K, double sum_abs) { return 1e-6 + 4.0 * K * std::ldexp(sum_abs, -24); }

float round_half(float v) { return numeric::half_to_float(numeric::float_to_half(v)); }

// One dispatch of the self-test shader on `pipeline` with the case's inputs, then the worst
// error over its outputs as a fraction of their bound.
class CaseRunner {
 public:
  CaseRunner(const Device& device, const PipelineLibrary& pipelines, VkPipeline pipeline, FragmentShape shape)
      : device_(device), pipelines_(pipelines), pipeline_(pipeline), shape_(shape),
        memory_(device, MemoryKind::Readback, 4ull << 20) {}

  double run(const Case& c) {
    const uint32_t M = shape_.m * c.tiles_m, N = shape_.n * c.tiles_n, K = shape_.k * c.k_steps;
    // GEMM: a [M, K], b [K, N] or [N, K] (column-major), c [M, N] f32, d [M, N].
    // Attention: q = a [M, K], keys = b [N, K], v = c [N, CM_N] f16, d = o [M, CM_N].
    const uint32_t out_cols = c.attention ? shape_.n : N;
    std::vector<uint16_t> a(size_t(M) * K), b(size_t(K) * N), v(size_t(N) * shape_.n);
    std::vector<float> acc(size_t(M) * N);
    for (auto& x : a) x = numeric::float_to_half(dist_(rng_));
    for (auto& x : b) x = numeric::float_to_half(dist_(rng_));
    for (auto& x : v) x = numeric::float_to_half(dist_(rng_));
    for (auto& x : acc) x = dist_(rng_);
    Allocation ta = copy_in(a.data(), a.size() * 2), tb = copy_in(b.data(), b.size() * 2);
    Allocation tc = c.attention ? copy_in(v.data(), v.size() * 2) : copy_in(acc.data(), acc.size() * 4);
    Allocation td = memory_.allocate(size_t(M) * out_cols * 4);
    std::memset(td.slice().mapped, 0xff, size_t(M) * out_cols * 4);  // NaN: every output must be written
    const S::Push push{.a = raw_address(ta.slice().address), .b = raw_address(tb.slice().address),
                       .c = raw_address(tc.slice().address), .d = raw_address(td.slice().address),
                       .tiles_m = c.tiles_m, .tiles_n = c.tiles_n, .k_steps = c.k_steps,
                       .b_col_major = c.b_col_major ? 1u : 0u, .scale = c.scale, .attention = c.attention ? 1u : 0u};
    CommandList cmd(device_);
    cmd.begin();
    cmd.dispatch(pipeline_, pipelines_.layout(), &push, sizeof(push), 1, 1, 1);
    cmd.end();
    cmd.submit_and_wait();
    std::vector<float> d(size_t(M) * out_cols);
    std::memcpy(d.data(), td.slice().mapped, d.size() * 4);
    return c.attention ? attention_error(c, M, N, K, a, b, v, d) : gemm_error(c, M, N, K, a, b, acc, d);
  }

 private:
  Allocation copy_in(const void* data, size_t bytes) {
    Allocation t = memory_.allocate(bytes);
    std::memcpy(t.slice().mapped, data, bytes);
    return t;
  }

  static double ratio(double err, double bound) { return std::isfinite(err) ? err / bound : 1e30; }

  // d = relu(scale * (c + a * b)); b holds [N, K] when column-major (as W in x * W^T), else [K, N].
  static double gemm_error(const Case& c, uint32_t M, uint32_t N, uint32_t K, const std::vector<uint16_t>& a,
                           const std::vector<uint16_t>& b, const std::vector<float>& acc, const std::vector<float>& d) {
    double worst = 0;
    for (uint32_t m = 0; m < M; ++m)
      for (uint32_t n = 0; n < N; ++n) {
        double sum = acc[size_t(m) * N + n], sum_abs = std::abs(sum);
        for (uint32_t k = 0; k < K; ++k) {
          const uint16_t bk = c.b_col_major ? b[size_t(n) * K + k] : b[size_t(k) * N + n];
          const double p = double(numeric::half_to_float(a[size_t(m) * K + k])) * numeric::half_to_float(bk);
          sum += p;
          sum_abs += std::abs(p);
        }
        const double expect = std::max(0.0, double(c.scale) * sum);
        worst = std::max(worst, ratio(std::abs(double(d[size_t(m) * N + n]) - expect), c.scale * tolerance(K, sum_abs)));
      }
    return worst;
  }

  // o = f16(scale * q keys^T) v over N keys. The kernel rounds its f32 scores to f16, the
  // reference its double ones: a score may round to the neighbouring half (2^-11 relative),
  // which the bound allows for each product.
  double attention_error(const Case& c, uint32_t M, uint32_t N, uint32_t K, const std::vector<uint16_t>& q,
                         const std::vector<uint16_t>& keys, const std::vector<uint16_t>& v,
                         const std::vector<float>& o) const {
    const uint32_t cols = shape_.n;
    double worst = 0;
    for (uint32_t m = 0; m < M; ++m) {
      std::vector<double> p(N);
      for (uint32_t j = 0; j < N; ++j) {
        double s = 0;
        for (uint32_t k = 0; k < K; ++k)
          s += double(numeric::half_to_float(q[size_t(m) * K + k])) * numeric::half_to_float(keys[size_t(j) * K + k]);
        p[j] = round_half(float(c.scale * s));
      }
      for (uint32_t n = 0; n < cols; ++n) {
        double sum = 0, sum_abs = 0;
        for (uint32_t j = 0; j < N; ++j) {
          const double x = p[j] * numeric::half_to_float(v[size_t(j) * cols + n]);
          sum += x;
          sum_abs += std::abs(x);
        }
        const double bound = tolerance(N, sum_abs) + std::ldexp(sum_abs, -9);
        worst = std::max(worst, ratio(std::abs(double(o[size_t(m) * cols + n]) - sum), bound));
      }
    }
    return worst;
  }

  const Device& device_;
  const PipelineLibrary& pipelines_;
  VkPipeline pipeline_;
  FragmentShape shape_;
  MemoryPool memory_;
  std::mt19937 rng_{13};
  std::uniform_real_distribution<float> dist_{-1.0f, 1.0f};
};

}  // namespace

FragmentSelfTest run_fragment_self_test(const Device& device, std::optional<FragmentApi> api, FragmentShape shape) {
  const DeviceCaps& caps = device.caps();
  FragmentSelfTest result;
  if (api) {
    const std::vector<FragmentShape> real = usable_fragment_shapes(caps, *api);
    if (std::find(real.begin(), real.end(), shape) == real.end()) {
      result.detail = "no usable cooperative-matrix shape";
      return result;
    }
  }
  const bool emulated = !api;
  const uint32_t lanes = caps.subgroup_size;
  // The attention case's keys: whole fragments for S (CM_N) and for P as an A operand (CM_K).
  const uint32_t keys = std::lcm(shape.n, shape.k);
  const Case cases[] = {{2, 3, 3, true, 0.75f}, {1, 2, 2, false, 1.25f}, {1, keys / shape.n, 2, true, 0.5f, true}};
  std::ostringstream detail;
  detail << shape.m << "x" << shape.n << "x" << shape.k << " " << (emulated ? "emulated" : fragment_api_name(*api))
         << ", subgroup " << lanes;
  try {
    PipelineLibrary pipelines(device);
    const PipelineKey key = pipeline_key<S>({.emu = emulated, .khr = api == FragmentApi::Khr},
                                            {.workgroup_size = lanes, .KEYS = keys, .CM_M = shape.m, .CM_N = shape.n,
                                             .CM_K = shape.k, .CM_SG = lanes},
                                            caps.subgroup_size_control ? lanes : 0, true);
    CaseRunner runner(device, pipelines, pipelines.get(key), shape);
    double worst = 0;
    for (const Case& c : cases) worst = std::max(worst, runner.run(c));
    result.max_error = worst;
    result.passed = worst < 1.0;
    detail << (result.passed ? ": passed" : ": FAILED") << " (GEMM and attention cases, worst error " << worst
           << " of the bound)";
  } catch (const std::exception& e) {
    result.passed = false;
    detail << ": FAILED (" << e.what() << ")";
  }
  result.detail = detail.str();
  return result;
}

FragmentSelfTest run_emulated_fragment_self_test(const Device& device) {
  return run_fragment_self_test(device, std::nullopt, emulated_fragment_shape());
}

FragmentApiState self_test_fragments(const Device& device, FragmentApi api) {
  FragmentApiState state;
  for (const FragmentShape& shape : usable_fragment_shapes(device.caps(), api)) {
    const FragmentSelfTest t = run_fragment_self_test(device, api, shape);
    state.self_test_detail += (state.self_test_detail.empty() ? "" : "; ") + t.detail;
    if (t.passed) state.passed.push_back(shape);
  }
  state.self_test = state.passed.empty() ? FragmentSelfTestState::Failed : FragmentSelfTestState::Passed;
  if (state.self_test_detail.empty()) state.self_test_detail = "no usable cooperative-matrix shape";
  return state;
}

}  // namespace longstream::vk
