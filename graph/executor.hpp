#pragma once
// Compiles a Graph: plans its memory, creates its pipelines (all of the graph's distinct
// keys at once, in parallel: PipelineLibrary::prepare) and records it into one command
// buffer once. Each run() uploads the inputs' staging copies, replays the
// recording with a single submit and makes the outputs readable on the host.
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "graph/graph.hpp"
#include "graph/memory_plan.hpp"
#include "runtime/command_list.hpp"
#include "runtime/context.hpp"

namespace longstream::graph {

struct ExecutorOptions {
  bool timestamps = false;  // per-op GPU timestamps (also on with LONGSTREAM_TIMINGS=1)
  // For a graph needed only later (a refresh's): its pipelines are created by the pipeline
  // library's workers while the caller goes on, and the first run() waits for them and
  // records the graph. Memory is planned and allocated at construction either way.
  bool pipelines_in_background = false;
};

struct OpTiming {
  std::string label;
  double ms = 0;
};

class CompiledGraph {
 public:
  CompiledGraph(vk::Context& ctx, Graph graph, ExecutorOptions options = {});
  ~CompiledGraph();
  CompiledGraph(const CompiledGraph&) = delete;
  CompiledGraph& operator=(const CompiledGraph&) = delete;

  // Host data for an Input (converted to its dtype) or a Params storage (raw bytes).
  void set_input(const Tensor& input, std::span<const float> values);
  void set_params(const Tensor& params, const void* data, size_t bytes);
  void run();
  // Reads an output (any view of an output storage) as floats after run().
  std::vector<float> read(const Tensor& output) const;
  std::vector<float> read(const std::string& output_name) const;

  // Timings of the last run (empty unless timestamps are on).
  const std::vector<OpTiming>& timings() const { return timings_; }
  double last_gpu_ms() const { return last_gpu_ms_; }
  const MemoryPlan& plan() const { return plan_; }
  uint64_t activation_bytes() const { return plan_.total_bytes; }
  size_t dispatch_count() const { return graph_.nodes().size(); }
  size_t barrier_count() const { return barriers_; }  // once recorded (a background graph: after run())
  const Graph& graph() const { return graph_; }

 private:
  // The allocation a storage lives in and its offset there (for copies and addresses).
  struct Placement {
    vk::BufferSlice slice;
    uint64_t offset = 0;
  };
  Placement placement_of(uint32_t storage) const;
  uint64_t address_of(const Tensor& t) const;
  std::vector<vk::PipelineKey> pipeline_keys() const;
  void resolve_pipelines_and_record();
  void record();
  // The texel views and descriptor sets of the nodes that read through texel buffers (one
  // set per such node, VK_NULL_HANDLE for the others); made at the first record().
  void make_texel_sets();
  void release_texel_sets();

  vk::Context& ctx_;
  Graph graph_;
  ExecutorOptions options_;
  MemoryPlan plan_;
  vk::Allocation activations_;
  std::map<uint32_t, vk::Allocation> device_inputs_, staging_in_, staging_out_, params_;
  std::vector<VkPipeline> pipelines_;
  VkDescriptorPool texel_pool_ = VK_NULL_HANDLE;
  std::vector<VkBufferView> texel_views_;
  std::vector<VkDescriptorSet> texel_sets_;
  vk::CommandList commands_;
  std::vector<OpTiming> timings_;
  double last_gpu_ms_ = 0;
  size_t barriers_ = 0;
};

}  // namespace longstream::graph
