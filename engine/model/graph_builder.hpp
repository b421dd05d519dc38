#pragma once
// What every part of the network needs while adding its ops to a graph: the graph,
// the weights (as graph tensors, one storage per weight), and per-resolution constant
// tables uploaded once and kept alive by the builder's owner.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/model/device_weights.hpp"
#include "graph/graph.hpp"

namespace longstream::model {

class GraphBuilder {
 public:
  GraphBuilder(vk::Context& ctx, graph::Graph& graph, const DeviceWeights& weights)
      : ctx_(ctx), graph_(graph), weights_(weights) {}

  graph::Graph& graph() { return graph_; }
  vk::Context& ctx() { return ctx_; }
  const DeviceWeights& weights() const { return weights_; }
  const weights::ModelConfig& config() const { return weights_.config(); }

  // A weight by name without the `longstream.` prefix.
  graph::Tensor w(const std::string& name);
  // A constant device tensor with host contents, uploaded now and owned by the builder
  // (move the builder's tables() into whatever outlives the compiled graph).
  graph::Tensor table(const std::string& name, graph::Shape shape, const std::vector<float>& values);
  std::vector<std::unique_ptr<graph::DeviceTensor>>& tables() { return tables_; }

  // Named intermediate tensors (stage outputs) that tests or tools may read back; the
  // caller decides which to mark as graph outputs.
  void trace(const std::string& name, const graph::Tensor& t) { traced_[name] = t; }
  const std::map<std::string, graph::Tensor>& traced() const { return traced_; }

 private:
  vk::Context& ctx_;
  graph::Graph& graph_;
  const DeviceWeights& weights_;
  std::map<const graph::DeviceTensor*, graph::Tensor> externals_;
  std::vector<std::unique_ptr<graph::DeviceTensor>> tables_;
  std::map<std::string, graph::Tensor> traced_;
};

}  // namespace longstream::model
