#pragma once
// The op test harness: builds a one-op graph on the device, runs it, and compares with
// a plain C++ reference at a per-op tolerance, over a table of awkward shapes.
#include <gtest/gtest.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "graph/executor.hpp"
#include "graph/graph.hpp"
#include "numeric/float16.hpp"
#include "numeric/int8_rows.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/device_fixture.hpp"

namespace longstream::testing {

// Builds graphs whose inputs are host vectors; keeps external tensors alive.
class OpRun {
 public:
  explicit OpRun(vk::Context& ctx) : ctx_(ctx), graph_(ctx.device()) {}
  graph::Graph& graph() { return graph_; }
  // A per-run input filled with `values`.
  graph::Tensor input(graph::Shape shape, std::vector<float> values) {
    graph::Tensor t = graph_.input("in" + std::to_string(inputs_.size()), shape);
    inputs_.emplace_back(t, std::move(values));
    return t;
  }
  // A persistent device tensor (like a weight), uploaded now.
  graph::Tensor constant(graph::Shape shape, const std::vector<float>& values, graph::DType dtype = graph::DType::F32) {
    externals_.push_back(std::make_unique<graph::DeviceTensor>(ctx_, shape, dtype, "const"));
    externals_.back()->upload(ctx_, values);
    return graph_.external(*externals_.back());
  }
  // A persistent tensor of bare int8 codes (like a K/V ring; its scales are another tensor).
  graph::Tensor int8_codes(graph::Shape shape, const std::vector<float>& codes) {
    externals_.push_back(
        std::make_unique<graph::DeviceTensor>(ctx_, shape, graph::DType::I8, "codes", graph::Int8Layout::Codes));
    externals_.back()->upload(ctx_, codes);
    return graph_.external(*externals_.back());
  }
  // Compiles, uploads, runs once and returns the named outputs.
  std::vector<std::vector<float>> run(const std::vector<graph::Tensor>& outputs) {
    for (size_t i = 0; i < outputs.size(); ++i) graph_.output(outputs[i], "out" + std::to_string(i));
    graph::CompiledGraph compiled(ctx_, std::move(graph_));
    for (const auto& [t, v] : inputs_) compiled.set_input(t, v);
    compiled.run();
    std::vector<std::vector<float>> result;
    for (const auto& t : outputs) result.push_back(compiled.read(t));
    return result;
  }

 private:
  vk::Context& ctx_;
  graph::Graph graph_;
  std::vector<std::pair<graph::Tensor, std::vector<float>>> inputs_;
  std::vector<std::unique_ptr<graph::DeviceTensor>> externals_;
};

// Values exactly representable in f16 (so f16-weight tests isolate kernel error).
inline std::vector<float> round_to_half(std::vector<float> v);
// The values an int8 weight of `rows` rows holds on the device: codes * row scales.
inline std::vector<float> round_to_int8_rows(const std::vector<float>& v, int64_t rows) {
  return numeric::dequantize_rows(numeric::quantize_rows(v, rows));
}
// The weights a GEMM sees exactly for a weight dtype (rows: the leading axis).
inline std::vector<float> as_stored(std::vector<float> v, graph::DType dtype, int64_t rows) {
  if (dtype == graph::DType::I8) return round_to_int8_rows(v, rows);
  return dtype == graph::DType::F16 ? round_to_half(std::move(v)) : v;
}
inline const char* weight_suffix(graph::DType dtype) {
  return dtype == graph::DType::F16 ? "_f16w" : dtype == graph::DType::I8 ? "_i8w" : "_f32w";
}

}  // namespace longstream::testing

#include "graph/device_tensor.hpp"
inline std::vector<float> longstream::testing::round_to_half(std::vector<float> v) {
  for (auto& x : v) x = numeric::half_to_float(numeric::float_to_half(x));
  return v;
}
