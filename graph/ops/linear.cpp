#include "graph/ops/linear.hpp"

#include <stdexcept>

#include "graph/kernel_choice.hpp"
#include "runtime/device.hpp"

namespace longstream::graph::ops {

Tensor linear(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, const LinearOptions& o) {
  const int64_t K = w.shape[1], N = w.shape[0];
  const int64_t x_ld = o.x_ld ? o.x_ld : K;
  if (w.shape.rank != 2) throw std::invalid_argument("linear: weight must be [N, K], got " + w.shape.str());
  if (x.shape.last() != K && !o.x_ld)
    throw std::invalid_argument("linear: x " + x.shape.str() + " does not match weight " + w.shape.str());
  if (x.dtype != DType::F32) throw std::invalid_argument("linear: activations are f32");
  const int64_t M = o.x_ld ? x.shape[0] : x.numel() / K;
  if (b.valid() && b.numel() != N) throw std::invalid_argument("linear: bias " + b.shape.str() + " for N = " + std::to_string(N));
  Tensor y = o.out.valid() ? o.out : g.transient(Shape{M, N});
  const int64_t y_ld = o.out_ld ? o.out_ld : N;
  if (!o.out.valid() && o.out_ld) throw std::invalid_argument("linear: out_ld needs out");

  Node node;
  node.label = o.epilogue == LinearEpilogue::Gelu ? "linear+gelu" : o.epilogue == LinearEpilogue::ResidualScale ? "linear+residual" : "linear";
  bool vec4 = K % 4 == 0 && x_ld % 4 == 0 && x.offset % 16 == 0 && w.offset % 16 == 0;
  uint32_t epilogue = static_cast<uint32_t>(o.epilogue);
  std::string suffix = w.dtype == DType::F16 ? "_f16w" : "";
  const uint64_t M_ = static_cast<uint64_t>(M), N_ = static_cast<uint64_t>(N);
  if (gemm_strategy(g.device()) == GemmStrategy::RegisterBlocked) {
    const uint32_t wg = 64, tm = 4, tn = 8;
    node.pipeline = {"linear_regblock" + suffix, {wg, tm, tn, epilogue, vec4 ? 1u : 0u}};
    split_groups(((M_ + tm - 1) / tm) * ((N_ + tn - 1) / tn), wg, node.groups);
  } else {
    const uint32_t tm = 4, tn = 4, bm = 64, bn = 64, bk = 16;
    node.pipeline = {"linear_tiled" + suffix, {(bm / tm) * (bn / tn), tm, tn, epilogue, vec4 ? 1u : 0u, bm, bn, bk}};
    split_groups(((M_ + bm - 1) / bm) * ((N_ + bn - 1) / bn) * 256, 256, node.groups);
  }
  Tensor none = x;  // placeholder address for absent optional pointers (never read)
  node.addresses = {x, w, b.valid() ? b : none, y,
                    o.residual.valid() ? o.residual : none, o.gamma.valid() ? o.gamma : none};
  node.scalar(static_cast<uint32_t>(M)).scalar(static_cast<uint32_t>(N)).scalar(static_cast<uint32_t>(K));
  node.scalar(static_cast<uint32_t>(x_ld)).scalar(static_cast<uint32_t>(y_ld)).scalar(b.valid() ? 1u : 0u);
  // Strided views touch a wider footprint than their shape; barriers must see all of it.
  Tensor x_span = x;
  if (o.x_ld) x_span.shape = Shape{M * x_ld};
  Tensor y_span = y;
  if (o.out_ld) y_span.shape = Shape{M * y_ld};
  node.reads = {x_span, w};
  if (b.valid()) node.reads.push_back(b);
  if (o.residual.valid()) {
    Tensor r = o.residual;
    if (o.out_ld) r.shape = Shape{M * y_ld};
    node.reads.push_back(r);
  }
  if (o.gamma.valid()) node.reads.push_back(o.gamma);
  node.writes = {y_span};
  node.flops = 2.0 * double(M) * double(N) * double(K);
  node.bytes_moved = double(x.bytes() + w.bytes() + y.bytes());
  if (o.epilogue == LinearEpilogue::ResidualScale && (!o.residual.valid() || !o.gamma.valid()))
    throw std::invalid_argument("linear: residual epilogue needs residual and gamma");
  g.add(std::move(node));
  return y;
}

}  // namespace longstream::graph::ops
