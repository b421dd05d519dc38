#include <cstdio>

#include "benchmarks/perf_cases.hpp"

namespace longstream::bench {

void attention_cases(PerfRunner&) { std::printf("attention: not built yet\n"); }

}  // namespace longstream::bench
