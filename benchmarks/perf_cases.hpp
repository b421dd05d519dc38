#pragma once
// Shapes and timing loop of the op perf mode.
#include <functional>
#include <string>
#include <utility>

#include "graph/executor.hpp"
#include "runtime/context.hpp"

namespace longstream::bench {

class PerfRunner {
 public:
  // `filter`: comma-separated label substrings; a case runs if its label contains one
  // (empty: every case).
  PerfRunner(vk::Context& ctx, int reps, std::string filter = "") : ctx_(ctx), reps_(reps), filter_(std::move(filter)) {}
  vk::Context& ctx() { return ctx_; }
  // Builds a graph with `build`, runs it `reps` times (0: the runner's count) and prints
  // the best GPU time with GFLOP/s and GB/s from the graph's op counts.
  void measure(const std::string& label, const std::function<void(graph::Graph&)>& build, int reps = 0);

 private:
  bool selected(const std::string& label) const;
  vk::Context& ctx_;
  int reps_;
  std::string filter_;
};

void gemm_cases(PerfRunner& runner);
void conv_cases(PerfRunner& runner);
void layer_norm_linear_cases(PerfRunner& runner);
void qkv_ring_cases(PerfRunner& runner);
void attention_cases(PerfRunner& runner);  // benchmarks/attention_cases.cpp

}  // namespace longstream::bench
