#include "graph/ops/gemm.hpp"

#include <stdexcept>

#include "graph/kernel_choice.hpp"

namespace longstream::graph::ops {

void gemm(Graph& g, const GemmArgs& a) {
  if (a.x.dtype != DType::F32 || a.y.dtype != DType::F32) throw std::invalid_argument(a.label + ": activations are f32");
  const bool residual = a.epilogue == Epilogue::ResidualScale || a.epilogue == Epilogue::Residual ||
                        a.epilogue == Epilogue::ReluResidual;
  if (residual && !a.residual.valid()) throw std::invalid_argument(a.label + ": epilogue needs a residual");
  if (a.epilogue == Epilogue::ResidualScale && !a.gamma.valid()) throw std::invalid_argument(a.label + ": needs gamma");
  const uint64_t M = static_cast<uint64_t>(a.M), N = static_cast<uint64_t>(a.N);
  const int64_t x_ld = a.x_ld ? a.x_ld : a.K;
  const int64_t y_ld = a.y_ld ? a.y_ld : a.N;
  // Vector loads along K need 4 consecutive, 16-byte aligned elements.
  const int64_t run = a.conv ? a.cin : x_ld;
  const bool vec4 = a.K % 4 == 0 && run % 4 == 0 && a.x.offset % 16 == 0 && a.w.offset % 16 == 0;
  const uint32_t epilogue = static_cast<uint32_t>(a.epilogue);
  const std::string suffix = a.w.dtype == DType::F16 ? "_f16w" : "";

  Node node;
  node.label = a.label;
  const uint32_t x_mode = a.conv ? 1 : 0, relu = a.relu_x ? 1 : 0, out_mode = a.shuffle ? 1 : 0;
  if (gemm_strategy(g.device()) == GemmStrategy::RegisterBlocked) {
    const uint32_t wg = 64, tm = 4, tn = 8;
    node.pipeline = {"linear_regblock" + suffix, {wg, tm, tn, epilogue, vec4 ? 1u : 0u, 0, 0, 0, x_mode, relu, out_mode}};
    split_groups(((M + tm - 1) / tm) * ((N + tn - 1) / tn), wg, node.groups);
  } else {
    const uint32_t tm = 4, tn = 4, bm = 64, bn = 64, bk = 16;
    node.pipeline = {"linear_tiled" + suffix,
                     {(bm / tm) * (bn / tn), tm, tn, epilogue, vec4 ? 1u : 0u, bm, bn, bk, x_mode, relu, out_mode}};
    split_groups(((M + bm - 1) / bm) * ((N + bn - 1) / bn) * 256, 256, node.groups);
  }
  const Tensor& none = a.x;  // stands in for absent optional pointers (never read)
  node.addresses = {a.x, a.w, a.b.valid() ? a.b : none, a.y, a.residual.valid() ? a.residual : none,
                    a.gamma.valid() ? a.gamma : none};
  auto u = [](int64_t v) { return static_cast<uint32_t>(v); };
  node.scalar(u(a.M)).scalar(u(a.N)).scalar(u(a.K)).scalar(u(x_ld)).scalar(u(y_ld)).scalar(a.b.valid() ? 1u : 0u);
  node.scalar(u(a.in_w)).scalar(u(a.in_h)).scalar(u(a.cin)).scalar(u(a.out_w));
  node.scalar(u(a.kh | (a.kw << 16))).scalar(u(a.stride | (a.pad << 16)));

  // Strided views touch a wider footprint than their shape; barriers must see all of it.
  Tensor x_span = a.x, y_span = a.y;
  if (!a.conv) x_span.shape = Shape{(a.M - 1) * x_ld + a.K};
  if (!a.shuffle) y_span.shape = Shape{(a.M - 1) * y_ld + a.N};
  node.reads = {x_span, a.w};
  if (a.b.valid()) node.reads.push_back(a.b);
  if (a.residual.valid()) node.reads.push_back(a.shuffle ? a.residual : [&] { Tensor r = a.residual; r.shape = y_span.shape; return r; }());
  if (a.gamma.valid()) node.reads.push_back(a.gamma);
  node.writes = {y_span};
  node.flops = 2.0 * double(a.M) * double(a.N) * double(a.K);
  node.bytes_moved = double(a.x.bytes() + a.w.bytes() + a.y.bytes());
  g.add(std::move(node));
}

}  // namespace longstream::graph::ops
