#pragma once
// Convolutions on HWC feature maps ([H, W, C] tensors), all through the GEMM:
// a k x k conv is an implicit-im2col GEMM, a 1x1 conv is a linear layer, and a
// transposed conv with kernel = stride is a linear layer with a pixel-shuffled store.
#include <vector>

#include "graph/ops/gemm.hpp"

namespace longstream::graph::ops {

struct ConvOptions {
  int64_t stride = 1, pad = 0;
  bool relu_input = false;             // conv(relu(x))
  Epilogue epilogue = Epilogue::None;  // Residual / ReluResidual add `residual` ([Hout, Wout, Cout])
  Tensor residual;
  Tensor out;
};

// x: [H, W, Cin]; w: [Cout, kh, kw, Cin] (see reorder_conv_weight); b: [Cout] or none.
Tensor conv2d(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, const ConvOptions& options = {});
// x: [H, W, Cin]; w: [s*s*Cout, Cin] (see reorder_conv_transpose_weight); b: [Cout].
Tensor conv_transpose2d(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, int64_t stride);

// PyTorch Conv2d weight [Cout, Cin, kh, kw] -> [Cout, kh, kw, Cin].
std::vector<float> reorder_conv_weight(const std::vector<float>& w, int64_t cout, int64_t cin, int64_t kh, int64_t kw);
// PyTorch ConvTranspose2d weight [Cin, Cout, s, s] -> [(a*s + b)*Cout + o, Cin].
std::vector<float> reorder_conv_transpose_weight(const std::vector<float>& w, int64_t cin, int64_t cout, int64_t s);

}  // namespace longstream::graph::ops
