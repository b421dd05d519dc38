#include "engine/model/graph_builder.hpp"

namespace longstream::model {

graph::Tensor GraphBuilder::w(const std::string& name) {
  const graph::DeviceTensor& t = weights_.get(name);
  auto it = externals_.find(&t);
  if (it != externals_.end()) return it->second;
  graph::Tensor g = graph_.external(t);
  externals_[&t] = g;
  return g;
}

graph::Tensor GraphBuilder::table(const std::string& name, graph::Shape shape, const std::vector<float>& values) {
  tables_.push_back(std::make_unique<graph::DeviceTensor>(ctx_, shape, graph::DType::F32, name));
  tables_.back()->upload(ctx_, values);
  return graph_.external(*tables_.back());
}

}  // namespace longstream::model
