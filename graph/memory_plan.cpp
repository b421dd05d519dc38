#include "graph/memory_plan.hpp"

#include <algorithm>
#include <numeric>

namespace longstream::graph {

MemoryPlan plan_memory(const Graph& graph, uint64_t alignment) {
  const auto& storages = graph.storages();
  const auto& nodes = graph.nodes();
  const size_t n = storages.size();
  std::vector<int64_t> first(n, -1), last(n, -1);
  auto touch = [&](const Tensor& t, int64_t i) {
    if (first[t.storage] < 0) first[t.storage] = i;
    last[t.storage] = i;
  };
  for (size_t i = 0; i < nodes.size(); ++i) {
    for (const auto& t : nodes[i].addresses) touch(t, static_cast<int64_t>(i));
    for (const auto& t : nodes[i].reads) touch(t, static_cast<int64_t>(i));
    for (const auto& t : nodes[i].writes) touch(t, static_cast<int64_t>(i));
  }
  MemoryPlan plan;
  plan.offsets.assign(n, MemoryPlan::kUnplaced);
  std::vector<size_t> order;
  for (size_t s = 0; s < n; ++s) {
    if (storages[s].kind != StorageKind::Transient) continue;
    if (storages[s].is_output) {  // read back after the last node
      if (first[s] < 0) first[s] = 0;
      last[s] = static_cast<int64_t>(nodes.size());
    }
    if (first[s] < 0) continue;
    order.push_back(s);
    plan.naive_bytes += (storages[s].bytes + alignment - 1) / alignment * alignment;
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return storages[a].bytes > storages[b].bytes; });
  struct Placed {
    uint64_t begin, end;
    int64_t first, last;
  };
  std::vector<Placed> placed;
  for (size_t s : order) {
    uint64_t size = (storages[s].bytes + alignment - 1) / alignment * alignment;
    std::vector<std::pair<uint64_t, uint64_t>> busy;
    for (const auto& p : placed)
      if (!(p.last < first[s] || last[s] < p.first)) busy.emplace_back(p.begin, p.end);
    std::sort(busy.begin(), busy.end());
    uint64_t offset = 0;
    for (const auto& [b, e] : busy) {
      if (offset + size <= b) break;
      offset = std::max(offset, e);
    }
    plan.offsets[s] = offset;
    placed.push_back({offset, offset + size, first[s], last[s]});
    plan.total_bytes = std::max(plan.total_bytes, offset + size);
  }
  return plan;
}

}  // namespace longstream::graph
