#include "graph/ops/layer_norm_linear.hpp"

#include <stdexcept>

#include "graph/ops/norm.hpp"

namespace longstream::graph::ops {

Tensor layer_norm_linear(Graph& g, const Tensor& x, const LayerNormAffine& ln, const Tensor& w, const Tensor& b,
                         const LinearOptions& o) {
  if (o.x_ld || o.ln_stats.valid()) throw std::invalid_argument("layer_norm_linear: x must be dense [M, K]");
  if (w.shape.rank != 2) throw std::invalid_argument("layer_norm_linear: weight must be [N, K], got " + w.shape.str());
  const int64_t K = w.shape[1];
  if (!ln.gamma.valid() || !ln.beta.valid()) throw std::invalid_argument("layer_norm_linear: needs the LayerNorm's gamma and beta");
  if (!g.policy().fuse_ln) return linear(g, layer_norm(g, x, K, ln.gamma, ln.beta, ln.eps), w, b, o);
  LinearOptions fused = o;
  fused.ln_stats = layer_norm_stats(g, x, K, ln.eps);
  fused.ln_gamma = ln.gamma;
  fused.ln_beta = ln.beta;
  return linear(g, x, w, b, fused);
}

}  // namespace longstream::graph::ops
