// Op perf mode: GFLOP/s (or GB/s) per op and shape on the chosen device, timed with GPU
// timestamps over repeated runs of a one-op graph.
//   op_perf [--device D] [--op gemm|conv|attention|ln-linear|qkv-ring|all] [--reps N] [--filter S1,S2,...]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "benchmarks/perf_cases.hpp"

int main(int argc, char** argv) {
  using namespace longstream;
  std::string device, op = "all", filter;
  int reps = 3;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "op_perf: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--device") device = value();
    else if (a == "--op") op = value();
    else if (a == "--reps") reps = std::atoi(value().c_str());
    else if (a == "--filter") filter = value();
    else if (a == "--help" || a == "-h") {
      std::printf("usage: op_perf [--device D] [--op gemm|conv|attention|ln-linear|qkv-ring|all] [--reps N] [--filter S1,S2,...]\n");
      return 0;
    } else {
      std::fprintf(stderr, "op_perf: unknown option '%s'\nusage: op_perf [--device D] [--op gemm|conv|attention|ln-linear|qkv-ring|all] [--reps N] [--filter S1,S2,...]\n", a.c_str());
      return 2;
    }
  }
  try {
    vk::Context ctx(vk::DeviceOptions{device, false});
    std::printf("device: %s (%s)\n", ctx.device().caps().name.c_str(), ctx.device().caps().type_name().c_str());
    bench::PerfRunner runner(ctx, reps, filter);
    if (op == "gemm" || op == "all") bench::gemm_cases(runner);
    if (op == "conv" || op == "all") bench::conv_cases(runner);
    if (op == "ln-linear" || op == "all") bench::layer_norm_linear_cases(runner);
    if (op == "qkv-ring" || op == "all") bench::qkv_ring_cases(runner);
    if (op == "attention" || op == "all") bench::attention_cases(runner);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "op_perf: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
