#include "graph/ops/elementwise.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {
namespace {

Tensor binary(Graph& g, const Tensor& a, const Tensor& b, Tensor out, uint32_t op, const char* label) {
  if (a.dtype != DType::F32 || b.dtype != DType::F32) throw std::invalid_argument(std::string(label) + ": f32 only");
  if (b.numel() == 0 || a.numel() % b.numel() != 0)
    throw std::invalid_argument(std::string(label) + ": cannot broadcast " + b.shape.str() + " over " + a.shape.str());
  if (!out.valid()) out = g.transient(a.shape);
  if (out.numel() != a.numel()) throw std::invalid_argument(std::string(label) + ": output size mismatch");
  Node node;
  node.label = label;
  using S = shaders::binary;
  node.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 256, .OP = op});
  node.set_push(S::Push{.a = node.address(a),
                        .b = node.address(b),
                        .c = node.address(out),
                        .n = static_cast<uint32_t>(a.numel()),
                        .nb = static_cast<uint32_t>(b.numel())});
  node.reads = {a, b};
  node.writes = {out};
  node.bytes_moved = double(a.bytes() * 2 + b.bytes());
  split_groups(static_cast<uint64_t>(a.numel()), 256, node.groups);
  g.add(std::move(node));
  return out;
}

}  // namespace

Tensor add(Graph& g, const Tensor& a, const Tensor& b, Tensor out) { return binary(g, a, b, out, 0, "add"); }
Tensor mul(Graph& g, const Tensor& a, const Tensor& b, Tensor out) { return binary(g, a, b, out, 1, "mul"); }

}  // namespace longstream::graph::ops
