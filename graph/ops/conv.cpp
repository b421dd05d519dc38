#include "graph/ops/conv.hpp"

#include <stdexcept>

namespace longstream::graph::ops {

Tensor conv2d(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, const ConvOptions& o) {
  if (x.shape.rank != 3 || w.shape.rank != 4 || w.shape[3] != x.shape[2])
    throw std::invalid_argument("conv2d: input " + x.shape.str() + " (HWC) does not match weight " + w.shape.str() +
                                " ([Cout, kh, kw, Cin])");
  const int64_t H = x.shape[0], W = x.shape[1], cin = x.shape[2];
  const int64_t cout = w.shape[0], kh = w.shape[1], kw = w.shape[2];
  const int64_t ho = (H + 2 * o.pad - kh) / o.stride + 1, wo = (W + 2 * o.pad - kw) / o.stride + 1;
  if (ho <= 0 || wo <= 0) throw std::invalid_argument("conv2d: empty output for input " + x.shape.str());
  GemmArgs a;
  a.x = x;
  a.w = w.reshape(Shape{cout, kh * kw * cin});
  a.b = b;
  a.y = o.out.valid() ? o.out : g.transient(Shape{ho, wo, cout});
  if (a.y.numel() != ho * wo * cout) throw std::invalid_argument("conv2d: output tensor has the wrong size");
  a.residual = o.residual;
  a.epilogue = o.epilogue;
  a.relu_x = o.relu_input;
  a.M = ho * wo;
  a.N = cout;
  a.K = kh * kw * cin;
  const bool pointwise = kh == 1 && kw == 1 && o.stride == 1 && o.pad == 0;
  a.conv = !pointwise;
  a.in_h = H;
  a.in_w = W;
  a.cin = cin;
  a.out_w = wo;
  a.kh = kh;
  a.kw = kw;
  a.stride = o.stride;
  a.pad = o.pad;
  a.label = pointwise ? "conv1x1" : "conv" + std::to_string(kh) + "x" + std::to_string(kw);
  gemm(g, a);
  return a.y;
}

Tensor conv_transpose2d(Graph& g, const Tensor& x, const Tensor& w, const Tensor& b, int64_t s) {
  if (x.shape.rank != 3 || w.shape.rank != 2 || w.shape[1] != x.shape[2] || w.shape[0] % (s * s) != 0)
    throw std::invalid_argument("conv_transpose2d: input " + x.shape.str() + " does not match weight " + w.shape.str());
  const int64_t H = x.shape[0], W = x.shape[1], cout = w.shape[0] / (s * s);
  GemmArgs a;
  a.x = x;
  a.w = w;
  a.b = b;
  a.y = g.transient(Shape{H * s, W * s, cout});
  a.M = H * W;
  a.N = w.shape[0];
  a.K = x.shape[2];
  a.y_ld = cout;
  a.shuffle = true;
  a.in_w = W;
  a.in_h = H;
  a.out_w = W * s;
  a.stride = s;
  a.label = "conv_transpose";
  gemm(g, a);
  return a.y;
}

std::vector<float> reorder_conv_weight(const std::vector<float>& w, int64_t cout, int64_t cin, int64_t kh, int64_t kw) {
  if (static_cast<int64_t>(w.size()) != cout * cin * kh * kw) throw std::invalid_argument("reorder_conv_weight: size");
  std::vector<float> out(w.size());
  for (int64_t o = 0; o < cout; ++o)
    for (int64_t c = 0; c < cin; ++c)
      for (int64_t y = 0; y < kh; ++y)
        for (int64_t x = 0; x < kw; ++x)
          out[static_cast<size_t>(((o * kh + y) * kw + x) * cin + c)] = w[static_cast<size_t>(((o * cin + c) * kh + y) * kw + x)];
  return out;
}

std::vector<float> reorder_conv_transpose_weight(const std::vector<float>& w, int64_t cin, int64_t cout, int64_t s) {
  if (static_cast<int64_t>(w.size()) != cin * cout * s * s) throw std::invalid_argument("reorder_conv_transpose_weight: size");
  std::vector<float> out(w.size());
  for (int64_t c = 0; c < cin; ++c)
    for (int64_t o = 0; o < cout; ++o)
      for (int64_t a = 0; a < s; ++a)
        for (int64_t b = 0; b < s; ++b)
          out[static_cast<size_t>(((a * s + b) * cout + o) * cin + c)] = w[static_cast<size_t>(((c * cout + o) * s + a) * s + b)];
  return out;
}

}  // namespace longstream::graph::ops
