#pragma once
// The one GEMM behind linear layers and convolutions: y = epilogue(X * W^T + b), where X
// is a dense matrix or an implicit im2col view of an HWC feature map, and the output may
// be pixel-shuffled (transposed conv with kernel = stride). See shaders/include/linear_common.glsl.
#include "graph/graph.hpp"

namespace longstream::graph::ops {

enum class Epilogue : uint32_t {
  None = 0,           // acc + b
  Gelu = 1,           // gelu(acc + b)
  ResidualScale = 2,  // res + gamma * (acc + b)
  Residual = 3,       // res + (acc + b)
  ReluResidual = 4,   // relu(res) + (acc + b)
  Relu = 5,           // relu(acc + b)
};

struct GemmArgs {
  Tensor x, w, b, y, residual, gamma;
  int64_t M = 0, N = 0, K = 0;
  int64_t x_ld = 0, y_ld = 0;
  Epilogue epilogue = Epilogue::None;
  bool relu_x = false;
  // LayerNorm fused into the x loads (dense x only): x -> (x - mean) * rstd * ln_gamma + ln_beta
  // with ln_stats [M, 2] (mean, rstd) from ops::layer_norm_stats and ln_gamma, ln_beta [K].
  Tensor ln_stats, ln_gamma, ln_beta;
  // Implicit im2col (conv): input map in_h x in_w x cin, kernel kh x kw, stride, pad.
  bool conv = false;
  int64_t in_h = 0, in_w = 0, cin = 0, out_w = 0, kh = 1, kw = 1, stride = 1, pad = 0;
  // Pixel shuffle of the output (transposed conv, kernel = stride).
  bool shuffle = false;
  std::string label = "linear";
};

void gemm(Graph& g, const GemmArgs& a);

}  // namespace longstream::graph::ops
