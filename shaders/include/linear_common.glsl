// Push constants, weight loads and the fused epilogue shared by the linear kernels.
layout(constant_id = 3) const uint EPILOGUE = 0;  // 0: bias, 1: bias + GELU, 2: res + gamma * (bias + acc)
layout(constant_id = 4) const bool VEC4 = false;  // K, ldx multiples of 4 and 16-byte aligned rows

layout(push_constant) uniform LinearParams {
  uint64_t x, w, b, y, res, gamma;
  uint M, N, K;
  uint ldx, ldy;  // row strides of x and of y / res, in elements
  uint has_bias;
} p;

#ifdef WEIGHT_F16
float load_w(uint i) { return float(Halfs(p.w).v[i]); }
vec4 load_w4(uint i) { return vec4(Halfs4(p.w).v[i >> 2]); }
#else
float load_w(uint i) { return Floats(p.w).v[i]; }
vec4 load_w4(uint i) { return Floats4(p.w).v[i >> 2]; }
#endif

void store_output(uint m, uint n, float acc) {
  float v = acc + (p.has_bias != 0 ? Floats(p.b).v[n] : 0.0);
  if (EPILOGUE == 1) v = gelu_erf(v);
  uint at = m * p.ldy + n;
  if (EPILOGUE == 2) v = Floats(p.res).v[at] + Floats(p.gamma).v[n] * v;
  Floats(p.y).v[at] = v;
}
