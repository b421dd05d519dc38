#include "graph/ops/pointwise.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"

namespace longstream::graph::ops {
namespace {
const char* unary_name(Unary op) {
  switch (op) {
    case Unary::Silu: return "silu";
    case Unary::Relu: return "relu";
    case Unary::Gelu: return "gelu";
    case Unary::Exp: return "exp";
    case Unary::InvLog: return "inv_log";
    case Unary::ExpP1: return "expp1";
    case Unary::ScaleBy: return "scale";
  }
  return "unary";
}
}  // namespace

Tensor unary(Graph& g, Unary op, const Tensor& x, const UnaryOptions& o) {
  const int64_t rows = o.rows ? o.rows : 1, cols = o.cols ? o.cols : x.numel();
  const int64_t x_ld = o.x_ld ? o.x_ld : cols, out_ld = o.out_ld ? o.out_ld : cols;
  if (op == Unary::ScaleBy && !o.scalar.valid()) throw std::invalid_argument("unary scale: needs a scalar tensor");
  Tensor out = o.out.valid() ? o.out : g.transient(o.rows ? Shape{rows, cols} : x.shape);
  Node node;
  node.label = unary_name(op);
  using S = shaders::unary;
  node.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 256, .OP = static_cast<uint32_t>(op)});
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.set_push(S::Push{.x = node.address(x),
                        .y = node.address(out),
                        .scalar = node.address(o.scalar.valid() ? o.scalar : x),
                        .rows = u(rows),
                        .cols = u(cols),
                        .x_ld = u(x_ld),
                        .y_ld = u(out_ld)});
  Tensor xs = x, os = out;
  xs.shape = Shape{(rows - 1) * x_ld + cols};
  os.shape = Shape{(rows - 1) * out_ld + cols};
  node.reads = {xs};
  if (o.scalar.valid()) node.reads.push_back(o.scalar);
  node.writes = {os};
  node.bytes_moved = double(rows * cols * 8);
  split_groups(static_cast<uint64_t>(rows * cols), 256, node.groups);
  g.add(std::move(node));
  return out;
}

Tensor upsample_bilinear(Graph& g, const Tensor& x, int64_t out_h, int64_t out_w) {
  if (x.shape.rank != 3) throw std::invalid_argument("upsample_bilinear: expects [H, W, C], got " + x.shape.str());
  const int64_t H = x.shape[0], W = x.shape[1], C = x.shape[2];
  Tensor out = g.transient(Shape{out_h, out_w, C});
  Node node;
  node.label = "upsample_bilinear";
  using S = shaders::upsample_bilinear;
  node.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 256});
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.set_push(S::Push{.x = node.address(x),
                        .y = node.address(out),
                        .in_h = u(H),
                        .in_w = u(W),
                        .out_h = u(out_h),
                        .out_w = u(out_w),
                        .C = u(C)});
  node.reads = {x};
  node.writes = {out};
  node.bytes_moved = double(out.bytes() + x.bytes());
  split_groups(static_cast<uint64_t>(out.numel()), 256, node.groups);
  g.add(std::move(node));
  return out;
}

Tensor mean_rows(Graph& g, const Tensor& x, int64_t rows, int64_t cols, int64_t ld) {
  Tensor out = g.transient(Shape{cols});
  Node node;
  node.label = "mean_rows";
  using S = shaders::mean_rows;
  node.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 64});
  node.set_push(S::Push{.x = node.address(x),
                        .y = node.address(out),
                        .rows = static_cast<uint32_t>(rows),
                        .cols = static_cast<uint32_t>(cols),
                        .ld = static_cast<uint32_t>(ld)});
  Tensor xs = x;
  xs.shape = Shape{(rows - 1) * ld + cols};
  node.reads = {xs};
  node.writes = {out};
  split_groups(static_cast<uint64_t>(cols), 64, node.groups);
  g.add(std::move(node));
  return out;
}

}  // namespace longstream::graph::ops
