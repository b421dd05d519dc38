#pragma once
// A graph of typed ops (dispatches) over tensors. Ops are added by the functions in
// graph/ops/*.hpp; the graph only knows storages, nodes and their push constants.
//
// Storage kinds:
//   Transient - activations; the memory planner packs them by lifetime.
//   Input     - device-local, filled from host staging at the start of every run.
//   External  - a persistent DeviceTensor (weights, KV caches), never planned.
//   Params    - small host-visible block the host rewrites between runs (per-run values
//               such as cache occupancy), read by kernels through its address.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "graph/device_tensor.hpp"
#include "graph/tensor.hpp"
#include "runtime/pipeline.hpp"

namespace longstream::vk {
class Device;
}

namespace longstream::graph {

enum class StorageKind { Transient, Input, External, Params };

struct Storage {
  StorageKind kind = StorageKind::Transient;
  uint64_t bytes = 0;
  std::string name;
  const DeviceTensor* external = nullptr;
  bool is_output = false;  // read back to the host after every run
  std::vector<uint8_t> initial;  // Params: contents written once at compile time
};

// Push constants of one dispatch: tensor addresses first (8 bytes each, resolved when the
// graph is compiled), then raw scalars.
struct Node {
  std::string label;  // op name for the timing breakdown
  vk::PipelineKey pipeline;
  std::vector<Tensor> addresses;
  std::vector<uint8_t> scalars;
  std::vector<Tensor> reads, writes;  // for barriers and lifetimes (addresses may be both)
  uint32_t groups[3] = {1, 1, 1};
  double flops = 0;        // for the perf mode
  double bytes_moved = 0;  // for the perf mode

  template <typename T>
  Node& scalar(T v) {
    static_assert(sizeof(T) == 4, "push scalars are 32-bit");
    size_t at = scalars.size();
    scalars.resize(at + 4);
    std::memcpy(scalars.data() + at, &v, 4);
    return *this;
  }
};

class Graph {
 public:
  explicit Graph(const vk::Device& device) : device_(&device) {}

  Tensor input(const std::string& name, Shape shape, DType dtype = DType::F32);
  Tensor external(const DeviceTensor& tensor);
  Tensor transient(Shape shape, DType dtype = DType::F32);
  Tensor params(const std::string& name, uint64_t bytes);
  // A small constant block (tables, key ranges) visible to kernels; a Params storage
  // written once when the graph is compiled.
  Tensor constant_u32(const std::string& name, const std::vector<uint32_t>& values);
  Tensor constant_f32(const std::string& name, const std::vector<float>& values, Shape shape = {});
  // Read back after every run (a view of a storage marks the whole storage).
  void output(const Tensor& t, const std::string& name);

  void add(Node node);

  const vk::Device& device() const { return *device_; }
  const std::vector<Storage>& storages() const { return storages_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  std::vector<Node>& nodes() { return nodes_; }
  const std::vector<std::pair<std::string, Tensor>>& outputs() const { return outputs_; }
  const std::vector<std::pair<std::string, Tensor>>& inputs() const { return inputs_; }

 private:
  Tensor make(StorageKind kind, Shape shape, DType dtype, const std::string& name);
  const vk::Device* device_;
  std::vector<Storage> storages_;
  std::vector<Node> nodes_;
  std::vector<std::pair<std::string, Tensor>> outputs_, inputs_;
};

}  // namespace longstream::graph
