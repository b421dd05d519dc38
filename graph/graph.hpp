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
#include <type_traits>
#include <vector>

#include "graph/device_tensor.hpp"
#include "graph/tensor.hpp"
#include "runtime/device.hpp"
#include "runtime/pipeline.hpp"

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

// One dispatch. Its push constants are the shader family's generated Push struct
// (shaders/shader_interface.hpp), whose address slots name tensors of `addresses`:
//   shaders::binary::Push p{.a = node.address(a), .b = node.address(b), .c = node.address(c), .n = n, .nb = nb};
//   node.set_push(p);
// The slots become device addresses when the graph is compiled.
// A tensor a kernel reads through a uniform texel buffer (set 0, binding = its index in
// Node::texels) in `format`; its offset must be a multiple of the device's
// minTexelBufferOffsetAlignment and its texels within maxTexelBufferElements (ops check).
struct TexelView {
  Tensor tensor;
  VkFormat format = VK_FORMAT_R32G32B32A32_SFLOAT;
};

struct Node {
  std::string label;  // op name for the timing breakdown
  vk::PipelineKey pipeline;
  std::vector<Tensor> addresses;
  std::vector<uint8_t> push;
  uint32_t address_slots = 0;         // the first address_slots * 8 bytes of push
  std::vector<Tensor> reads, writes;  // for barriers and lifetimes (addresses may be both)
  std::vector<TexelView> texels;      // at most vk::kTexelBindings, also listed in reads
  uint32_t groups[3] = {1, 1, 1};
  double flops = 0;        // for the perf mode
  double bytes_moved = 0;  // for the perf mode
  // The per-problem choice of a kernel that makes one (the cooperative-matrix GEMM and flash
  // attention: extension, fragment shape, tiles), for the bench JSON; empty for the others.
  std::string choice;

  shaders::Address address(const Tensor& t) {
    addresses.push_back(t);
    return {static_cast<uint32_t>(addresses.size() - 1), 0};
  }
  template <class Push>
  void set_push(const Push& p) {
    static_assert(std::is_trivially_copyable_v<Push> && sizeof(Push) <= vk::kPushConstantBytes);
    push.resize(sizeof(Push));
    std::memcpy(push.data(), &p, sizeof(Push));
    address_slots = Push::kAddressSlots;
  }
};

class Graph {
 public:
  // Ops choose kernels by `policy` (by default the device's).
  explicit Graph(const vk::Device& device) : Graph(device, device.kernel_policy()) {}
  Graph(const vk::Device& device, const vk::KernelPolicy& policy) : device_(&device), policy_(policy) {}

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
  const vk::KernelPolicy& policy() const { return policy_; }
  const std::vector<Storage>& storages() const { return storages_; }
  const std::vector<Node>& nodes() const { return nodes_; }
  std::vector<Node>& nodes() { return nodes_; }
  const std::vector<std::pair<std::string, Tensor>>& outputs() const { return outputs_; }
  const std::vector<std::pair<std::string, Tensor>>& inputs() const { return inputs_; }

 private:
  Tensor make(StorageKind kind, Shape shape, DType dtype, const std::string& name);
  const vk::Device* device_;
  vk::KernelPolicy policy_;
  std::vector<Storage> storages_;
  std::vector<Node> nodes_;
  std::vector<std::pair<std::string, Tensor>> outputs_, inputs_;
};

}  // namespace longstream::graph
