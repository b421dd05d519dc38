#include "graph/ops/norm.hpp"

#include <stdexcept>

#include "graph/workgroups.hpp"
#include "runtime/device.hpp"

namespace longstream::graph::ops {
namespace {

Node layer_norm_node(const Graph& g, const Tensor& x, const Tensor& y, const Tensor& gamma,
                     const Tensor& beta, const Tensor& mod, int64_t rows, int64_t C, int64_t x_ld, int64_t y_ld,
                     float eps, uint32_t mode) {
  Node node;
  node.label = mode == 0 ? "layer_norm" : mode == 1 ? "adaln" : "layer_norm_stats";
  const bool affine = gamma.valid();
  // A row per subgroup where the policy says the device can pin the subgroup size; else
  // a 64-wide workgroup with a shared-memory reduction.
  const bool subgroup = g.policy().norm == vk::NormKernel::Subgroup;
  const uint32_t wg = subgroup ? g.device().caps().subgroup_size : 64;
  using S = shaders::layer_norm;
  node.pipeline = vk::pipeline_key<S>({.subgroup = subgroup}, {.workgroup_size = wg, .MODE = mode, .AFFINE = affine ? 1u : 0u},
                                      subgroup ? wg : 0u);
  node.set_push(S::Push{.x = node.address(x),
                        .y = node.address(y),
                        .gamma = node.address(affine ? gamma : x),
                        .beta = node.address(affine ? beta : x),
                        .mod = node.address(mod.valid() ? mod : x),
                        .rows = static_cast<uint32_t>(rows),
                        .C = static_cast<uint32_t>(C),
                        .x_ld = static_cast<uint32_t>(x_ld),
                        .y_ld = static_cast<uint32_t>(y_ld),
                        .eps = eps});
  Tensor xs = x, ys = y;
  xs.shape = Shape{(rows - 1) * x_ld + C};
  ys.shape = mode == 2 ? Shape{rows * 2} : Shape{(rows - 1) * y_ld + C};
  node.reads = {xs};
  if (affine) node.reads.insert(node.reads.end(), {gamma, beta});
  if (mod.valid()) node.reads.push_back(mod);
  node.writes = {ys};
  node.bytes_moved = double(rows * C * (mode == 2 ? 4 : 8));
  split_groups(static_cast<uint64_t>(rows) * wg, wg, node.groups);  // one workgroup per row
  return node;
}

}  // namespace

Tensor layer_norm(Graph& g, const Tensor& x, int64_t C, const Tensor& gamma, const Tensor& beta, float eps,
                  const LayerNormOptions& o) {
  if (gamma.valid() != beta.valid()) throw std::invalid_argument("layer_norm: gamma and beta go together");
  if (gamma.valid() && (gamma.numel() != C || beta.numel() != C)) throw std::invalid_argument("layer_norm: affine size");
  const int64_t x_ld = o.x_ld ? o.x_ld : C;
  const int64_t rows = o.rows ? o.rows : x.numel() / C;
  Tensor y = o.out.valid() ? o.out : g.transient(Shape{rows, C});
  const int64_t y_ld = o.out_ld ? o.out_ld : C;
  g.add(layer_norm_node(g, x, y, gamma, beta, Tensor{}, rows, C, x_ld, y_ld, eps, 0));
  return y;
}

Tensor layer_norm_stats(Graph& g, const Tensor& x, int64_t C, float eps, const LayerNormOptions& o) {
  if (o.out.valid() || o.out_ld) throw std::invalid_argument("layer_norm_stats: writes a new [rows, 2] tensor");
  const int64_t x_ld = o.x_ld ? o.x_ld : C;
  const int64_t rows = o.rows ? o.rows : x.numel() / C;
  Tensor y = g.transient(Shape{rows, 2});
  g.add(layer_norm_node(g, x, y, Tensor{}, Tensor{}, Tensor{}, rows, C, x_ld, 2, eps, 2));
  return y;
}

Tensor adaln_modulate(Graph& g, const Tensor& x, const Tensor& mod, float eps, Tensor out) {
  const int64_t C = x.shape.last(), rows = x.numel() / C;
  if (mod.numel() != rows * 3 * C) throw std::invalid_argument("adaln: modulation " + mod.shape.str() + " for " + x.shape.str());
  if (!out.valid()) out = g.transient(x.shape);
  g.add(layer_norm_node(g, x, out, Tensor{}, Tensor{}, mod, rows, C, C, C, eps, 1));
  return out;
}

}  // namespace longstream::graph::ops
