// Push constants, operand loads and the fused epilogue shared by the GEMM kernels.
//
// One GEMM serves every dense layer of the network:
//   X_MODE 0: x is a dense [M, K] matrix (row stride ldx)                 - nn.Linear, 1x1 conv
//   X_MODE 1: x is an HWC feature map read as implicit im2col rows        - k x k conv, stride s, pad p
//             (W reordered on the host to [Cout, kh, kw, Cin], so k = (ky*kw + kx)*Cin + ci)
//   X_MODE 2: x is a dense matrix LayerNorm'd as it is loaded             - LayerNorm fused into the GEMM
//             (x - mean[m]) * rstd[m] * ln_w[k] + ln_b[k], with (mean, rstd) per row from
//             layer_norm.comp's statistics mode: the expression and values of the LayerNorm kernel
//   WEIGHT_I8: W holds symmetric int8 codes of per-row (per-output-channel) scales w_scale[n]:
//             the loads give the codes, and store_output multiplies the k sum by its column's
//             scale (sum_k x*q*s = s * sum_k x*q), exact on every family (codes are exact in f16)
//   OUT_MODE 1: pixel shuffle for a transposed conv with kernel = stride s:
//             n = (a*s + b)*Cout + o of input pixel m = (i, j) -> out pixel (s*i + a, s*j + b), channel o
layout(constant_id = 3) const uint EPILOGUE = 0;  // see store_output
layout(constant_id = 8) const uint X_MODE = 0;
layout(constant_id = 9) const bool X_RELU = false;  // relu(x) on load (residual conv units)
layout(constant_id = 10) const uint OUT_MODE = 0;

layout(push_constant) uniform LinearParams {
  uvec2 x, w, b, y, res, gamma;
  uvec2 stats, ln_w, ln_b;  // X_MODE 2: [M, 2] (mean, rstd) and the LayerNorm's affine [K]
  uvec2 w_scale;            // WEIGHT_I8: [N] f32 row scales of W
  uint M, N, K;
  uint ldx, ldy;  // row strides of x and of y / res, in elements
  uint has_bias;
  uint in_w, in_h, cin, out_w;  // conv geometry (X_MODE 1, OUT_MODE 1)
  uint kernel;                  // kh | kw << 16
  uint stride_pad;              // stride | pad << 16
} p;

#if defined(WEIGHT_F16)
float load_w(uint i) { return float(Halfs(p.w).v[i]); }
#elif defined(WEIGHT_I8)
#extension GL_EXT_shader_8bit_storage : require
layout(buffer_reference, std430, buffer_reference_align = 1) buffer Int8s { int8_t v[]; };
float load_w(uint i) { return float(int(Int8s(p.w).v[i])); }  // the code: its scale comes in store_output
#else
float load_w(uint i) { return Floats(p.w).v[i]; }
#endif

// Input pixel element index for implicit im2col, or -1 for zero padding.
int conv_source(uint m, uint k) {
  uint kw = p.kernel >> 16, stride = p.stride_pad & 0xffffu, pad = p.stride_pad >> 16;
  uint oy = m / p.out_w, ox = m % p.out_w;
  uint tap = k / p.cin, ci = k % p.cin;
  int iy = int(oy * stride + tap / kw) - int(pad), ix = int(ox * stride + tap % kw) - int(pad);
  if (iy < 0 || ix < 0 || iy >= int(p.in_h) || ix >= int(p.in_w)) return -1;
  return (iy * int(p.in_w) + ix) * int(p.cin) + int(ci);
}

// LayerNorm of one x value (X_MODE 2), in the LayerNorm kernel's order of operations.
float layer_normed(float v, float mean, float rstd, uint k) {
  float normed = (v - mean) * rstd;
  return normed * Floats(p.ln_w).v[k] + Floats(p.ln_b).v[k];
}

float load_x(uint m, uint k) {
  float v;
  if (X_MODE == 0) {
    v = Floats(p.x).v[m * p.ldx + k];
  } else if (X_MODE == 2) {
    v = layer_normed(Floats(p.x).v[m * p.ldx + k], Floats(p.stats).v[2 * m], Floats(p.stats).v[2 * m + 1], k);
  } else {
    int at = conv_source(m, k);
    v = at < 0 ? 0.0 : Floats(p.x).v[at];
  }
  return X_RELU ? max(v, 0.0) : v;
}

// EPILOGUE: 0 acc+b | 1 gelu(acc+b) | 2 res + gamma*(acc+b) | 3 res + (acc+b)
//           4 relu(res) + (acc+b) | 5 relu(acc+b)
void store_output(uint m, uint n, float acc) {
  uint bias_index = n, at;
  if (OUT_MODE == 1) {
    uint s = p.stride_pad & 0xffffu, cout = p.N / (s * s);
    uint o = n % cout, ab = n / cout, a = ab / s, b = ab % s;
    uint i = m / p.in_w, j = m % p.in_w;
    at = ((s * i + a) * p.out_w + (s * j + b)) * p.ldy + o;
    bias_index = o;
  } else {
    at = m * p.ldy + n;
  }
#ifdef WEIGHT_I8
  acc *= Floats(p.w_scale).v[n];
#endif
  float v = acc + (p.has_bias != 0 ? Floats(p.b).v[bias_index] : 0.0);
  if (EPILOGUE == 1) v = gelu_erf(v);
  if (EPILOGUE == 2) v = Floats(p.res).v[at] + Floats(p.gamma).v[n] * v;
  if (EPILOGUE == 3) v = Floats(p.res).v[at] + v;
  if (EPILOGUE == 4) v = max(Floats(p.res).v[at], 0.0) + v;
  if (EPILOGUE == 5) v = max(v, 0.0);
  Floats(p.y).v[at] = v;
}
