#pragma once
// Packs the transient storages of a graph into one buffer: two storages may share
// memory when their lifetimes (first to last node touching them) do not overlap.
#include <cstdint>
#include <vector>

#include "graph/graph.hpp"

namespace longstream::graph {

struct MemoryPlan {
  static constexpr uint64_t kUnplaced = UINT64_MAX;
  std::vector<uint64_t> offsets;  // per storage; kUnplaced for non-transient or unused
  uint64_t total_bytes = 0;       // size of the packed activation buffer
  uint64_t naive_bytes = 0;       // what one allocation per tensor would need
};

MemoryPlan plan_memory(const Graph& graph, uint64_t alignment = 256);

}  // namespace longstream::graph
