#version 460
// dst[r * dst_ld + c] = src[r * src_ld + c] for a rows x cols block: slices, token-axis
// concatenation and channel-axis placement are all this copy. Converts f32 <-> f16.
// variants: f16src=SRC_F16 f16dst=DST_F16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(local_size_x_id = 0) in;

layout(push_constant) uniform Params {
  uvec2 src, dst;
  uint rows, cols, src_ld, dst_ld;
} p;

void main() {
  uint i = flat_invocation();
  if (i >= p.rows * p.cols) return;
  uint r = i / p.cols, c = i % p.cols;
#ifdef SRC_F16
  float v = float(Halfs(p.src).v[r * p.src_ld + c]);
#else
  float v = Floats(p.src).v[r * p.src_ld + c];
#endif
#ifdef DST_F16
  Halfs(p.dst).v[r * p.dst_ld + c] = float16_t(v);
#else
  Floats(p.dst).v[r * p.dst_ld + c] = v;
#endif
}
