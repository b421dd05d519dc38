#include "graph/ops/linear.hpp"

#include <stdexcept>

namespace longstream::graph::ops {

Tensor linear(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, const LinearOptions& o) {
  if (w.shape.rank != 2) throw std::invalid_argument("linear: weight must be [N, K], got " + w.shape.str());
  const int64_t N = w.shape[0], K = w.shape[1];
  if (!o.x_ld && x.shape.last() != K)
    throw std::invalid_argument("linear: x " + x.shape.str() + " does not match weight " + w.shape.str());
  if (b.valid() && b.numel() != N) throw std::invalid_argument("linear: bias " + b.shape.str() + " for N = " + std::to_string(N));
  if (!o.out.valid() && o.out_ld) throw std::invalid_argument("linear: out_ld needs out");
  GemmArgs a;
  a.M = o.x_ld ? x.shape[0] : x.numel() / K;
  a.N = N;
  a.K = K;
  a.x = x;
  a.w = w;
  a.b = b;
  a.y = o.out.valid() ? o.out : g.transient(Shape{a.M, N});
  a.x_ld = o.x_ld;
  a.y_ld = o.out_ld;
  a.residual = o.residual;
  a.gamma = o.gamma;
  a.epilogue = o.epilogue;
  a.ln_stats = o.ln_stats;
  a.ln_gamma = o.ln_gamma;
  a.ln_beta = o.ln_beta;
  a.label = o.epilogue == Epilogue::None ? "linear" : o.epilogue == Epilogue::Gelu ? "linear+gelu" : "linear+residual";
  gemm(g, a);
  return a.y;
}

}  // namespace longstream::graph::ops
