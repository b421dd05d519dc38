// Cooperative-matrix fragments: the only code that differs between a tensor-core kernel
// and its emulation. A kernel written on these primitives is built three times (the
// `// variants:` alternatives emu=COOPMAT_EMULATED|khr=COOPMAT_KHR): the real one on
// GL_NV_cooperative_matrix (neither defined), the real one on GL_KHR_cooperative_matrix
// (COOPMAT_KHR: AMD, Intel and current NVIDIA drivers; needs glslang >= 13, so it is built
// only where one is configured), and a plain-GLSL emulation (subgroup shuffles, per-lane
// arrays) with the same semantics, which lavapipe runs, so everything except these
// primitives is tested without a GPU.
// Include after common.glsl (16-bit types, buffer references).
//
// Shapes (specialization constants 20-23, set by the host):
//   CM_M, CM_N, CM_K  one multiply-accumulate D (CM_M x CM_N, f32) += A (CM_M x CM_K, f16)
//                     * B (CM_K x CM_N, f16). Real variant: a shape the device reports for
//                     f16 * f16 + f32 -> f32 at subgroup scope (runtime/cooperative_matrix.hpp);
//                     emulation: any sizes.
//   CM_SG             lanes per fragment: the subgroup size the pipeline runs at. The host
//                     pins it (requiredSubgroupSize, full subgroups) and makes the workgroup
//                     size a multiple of it.
//
// Types: CmA (f16, CM_M x CM_K), CmB (f16, CM_K x CM_N), CmAcc (f32, CM_M x CM_N). A
// fragment belongs to one subgroup; which lane holds which element is unspecified.
//
// Primitives (every one is a subgroup operation: call it in subgroup-uniform control flow
// with every lane of a full subgroup active, with the same arguments on every lane):
//   cm_fill_acc(frag, VALUE), cm_fill_a(frag, VALUE), cm_fill_b(frag, VALUE)
//       (macros) every element VALUE (rounded to f16 for A and B).
//   cm_load_a(frag, ARRAY, offset, stride, col_major)    ARRAY holds float16_t
//   cm_load_b(frag, ARRAY, offset, stride, col_major)    ARRAY holds float16_t
//   cm_load_acc(frag, ARRAY, offset, stride, col_major)  ARRAY holds float
//   cm_store_acc(frag, ARRAY, offset, stride, col_major) ARRAY holds float
//       (macros) ARRAY is a 1D array variable: a `shared` array, or a tensor through its
//       address, e.g. Halfs(p.w).v. Element (r, c) is ARRAY[offset + r * stride + c]
//       (row-major) or ARRAY[offset + c * stride + r] (col_major true); offset and stride
//       are in elements. For the real variant keep offset and stride multiples of 16 bytes
//       (8 halves, 4 floats) and the start 16-byte aligned. col_major must be a constant
//       expression (KHR takes the layout as a SPIR-V constant). A transposed operand is a
//       column-major load: Q * K^T takes K rows [keys, d] as B with col_major = true and
//       stride = the row stride of K; x * W^T takes W [N, K] the same way. The macros may
//       evaluate offset and stride more than once: pass expressions without side effects.
//   cm_mul_add(inout CmAcc c, CmA a, CmB b)   c += a * b (f32 accumulation)
//   cm_acc_scale(inout CmAcc c, float s)      c *= s (s uniform over the subgroup)
//   cm_acc_add(inout CmAcc c, CmAcc d)        c += d
//   cm_acc_apply(frag, FUNC)                  (macro) frag[e] = FUNC(frag[e]) for every element,
//       FUNC a `float FUNC(float)` that does not depend on the element's position.
//   cm_subgroup_sync()                        shared-memory barrier within the subgroup.
//
// Fragments are variables, never values: do not assign (`=`), return or construct them
// (glslang refuses assignment of the emulation's structs, whose arrays are sized by
// specialization constants); fill or load them, and pass them to functions as in/inout
// parameters. Arrays of fragments are fine (CmAcc acc[4]).
//
// Per-row or per-element work (softmax running max and sums, epilogues that depend on the
// row or column, conversion of an accumulator into an A operand as in P * V): lanes do not
// know which elements they hold, so go through shared memory: cm_store_acc to a shared
// float array, cm_subgroup_sync(), work on it with ordinary per-lane loops (e.g. lane l
// takes rows l, l + CM_SG, ...), cm_subgroup_sync(), then cm_load_acc it back, or write it
// as float16_t into another shared array and cm_load_a it.
//
// Synchronisation is the caller's: loads from shared memory that other invocations wrote
// need barrier() (other subgroups) or cm_subgroup_sync() (this subgroup) between the
// writes and the load, and the same between a cm_store_* and reading its result; reuse of
// a shared area needs the same barrier after its last reader. The primitives themselves
// neither read nor write shared memory beyond their ARRAY arguments.
//
// Real variants: the module declares CooperativeMatrixNV (or CooperativeMatrixKHR) and the
// Vulkan memory model, so the device must have VK_NV_cooperative_matrix (or
// VK_KHR_cooperative_matrix) with its cooperativeMatrix feature and vulkanMemoryModel
// enabled (runtime/device.cpp does, where the policy allows it).
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_EXT_control_flow_attributes : require

layout(constant_id = 20) const uint CM_M = 16;
layout(constant_id = 21) const uint CM_N = 16;
layout(constant_id = 22) const uint CM_K = 16;
layout(constant_id = 23) const uint CM_SG = 32;

#define cm_subgroup_sync() \
  {                        \
    subgroupMemoryBarrierShared(); \
    subgroupBarrier();     \
  }

#if defined(COOPMAT_KHR)
// ---- GL_KHR_cooperative_matrix ----------------------------------------------------------
#extension GL_KHR_cooperative_matrix : require
#extension GL_KHR_memory_scope_semantics : require

#define CmA coopmat<float16_t, gl_ScopeSubgroup, CM_M, CM_K, gl_MatrixUseA>
#define CmB coopmat<float16_t, gl_ScopeSubgroup, CM_K, CM_N, gl_MatrixUseB>
#define CmAcc coopmat<float, gl_ScopeSubgroup, CM_M, CM_N, gl_MatrixUseAccumulator>
#define cm_layout(col_major) ((col_major) ? gl_CooperativeMatrixLayoutColumnMajor : gl_CooperativeMatrixLayoutRowMajor)

#define cm_fill_acc(frag, VALUE) frag = CmAcc(float(VALUE))
#define cm_fill_a(frag, VALUE) frag = CmA(float16_t(VALUE))
#define cm_fill_b(frag, VALUE) frag = CmB(float16_t(VALUE))

#define cm_load_a(frag, ARRAY, offset, stride, col_major) coopMatLoad(frag, ARRAY, offset, stride, cm_layout(col_major))
#define cm_load_b(frag, ARRAY, offset, stride, col_major) coopMatLoad(frag, ARRAY, offset, stride, cm_layout(col_major))
#define cm_load_acc(frag, ARRAY, offset, stride, col_major) coopMatLoad(frag, ARRAY, offset, stride, cm_layout(col_major))
#define cm_store_acc(frag, ARRAY, offset, stride, col_major) coopMatStore(frag, ARRAY, offset, stride, cm_layout(col_major))

void cm_mul_add(inout CmAcc c, CmA a, CmB b) { c = coopMatMulAdd(a, b, c); }
void cm_acc_scale(inout CmAcc c, float s) { c = c * s; }
void cm_acc_add(inout CmAcc c, CmAcc d) { c = c + d; }

#define cm_acc_apply(frag, FUNC)                                    \
  {                                                                 \
    for (int cm_e = 0; cm_e < frag.length(); ++cm_e) frag[cm_e] = FUNC(frag[cm_e]); \
  }

#elif !defined(COOPMAT_EMULATED)
// ---- GL_NV_cooperative_matrix -----------------------------------------------------------
#extension GL_NV_cooperative_matrix : require
#extension GL_KHR_memory_scope_semantics : require

#define CmA fcoopmatNV<16, gl_ScopeSubgroup, CM_M, CM_K>
#define CmB fcoopmatNV<16, gl_ScopeSubgroup, CM_K, CM_N>
#define CmAcc fcoopmatNV<32, gl_ScopeSubgroup, CM_M, CM_N>

#define cm_fill_acc(frag, VALUE) frag = CmAcc(float(VALUE))
#define cm_fill_a(frag, VALUE) frag = CmA(float16_t(VALUE))
#define cm_fill_b(frag, VALUE) frag = CmB(float16_t(VALUE))

#define cm_load_a(frag, ARRAY, offset, stride, col_major) coopMatLoadNV(frag, ARRAY, offset, stride, col_major)
#define cm_load_b(frag, ARRAY, offset, stride, col_major) coopMatLoadNV(frag, ARRAY, offset, stride, col_major)
#define cm_load_acc(frag, ARRAY, offset, stride, col_major) coopMatLoadNV(frag, ARRAY, offset, stride, col_major)
#define cm_store_acc(frag, ARRAY, offset, stride, col_major) coopMatStoreNV(frag, ARRAY, offset, stride, col_major)

void cm_mul_add(inout CmAcc c, CmA a, CmB b) { c = coopMatMulAddNV(a, b, c); }
void cm_acc_scale(inout CmAcc c, float s) { c = c * s; }
void cm_acc_add(inout CmAcc c, CmAcc d) { c = c + d; }

#define cm_acc_apply(frag, FUNC)                                    \
  {                                                                 \
    for (int cm_e = 0; cm_e < frag.length(); ++cm_e) frag[cm_e] = FUNC(frag[cm_e]); \
  }

#else
// ---- Emulation: lane l of the subgroup holds rows l, l + CM_SG, l + 2 CM_SG, ... of a
// fragment, every column; rows past the fragment's height are padding (zero after a load,
// never stored). The multiply-accumulate broadcasts B's rows with subgroup shuffles (one
// broadcast instruction on llvmpipe for a uniform lane index); A's rows are the lane's own.
#extension GL_KHR_shader_subgroup_shuffle : require

const uint CM_ROWS_M = (CM_M + CM_SG - 1) / CM_SG;  // rows of A and accumulators per lane
const uint CM_ROWS_K = (CM_K + CM_SG - 1) / CM_SG;  // rows of B per lane
// Flat arrays (row slot i, column c at i * width + c): glslang rejects 2D arrays sized by
// specialization-constant expressions.
struct CmA {
  float16_t v[CM_ROWS_M * CM_K];
};
struct CmB {
  float16_t v[CM_ROWS_K * CM_N];
};
struct CmAcc {
  float v[CM_ROWS_M * CM_N];
};

#define cm_fill_acc(frag, VALUE)                                                    \
  {                                                                             \
    const float cm_v = float(VALUE);                                                \
    [[unroll]] for (uint cm_e = 0; cm_e < CM_ROWS_M * CM_N; ++cm_e) frag.v[cm_e] = cm_v; \
  }
#define cm_fill_a(frag, VALUE)                                                      \
  {                                                                             \
    const float16_t cm_v = float16_t(VALUE);                                        \
    [[unroll]] for (uint cm_e = 0; cm_e < CM_ROWS_M * CM_K; ++cm_e) frag.v[cm_e] = cm_v; \
  }
#define cm_fill_b(frag, VALUE)                                                      \
  {                                                                             \
    const float16_t cm_v = float16_t(VALUE);                                        \
    [[unroll]] for (uint cm_e = 0; cm_e < CM_ROWS_K * CM_N; ++cm_e) frag.v[cm_e] = cm_v; \
  }

// Element (r, c) of a fragment in an array: see the header.
uint cm_element(uint offset, uint stride, bool col_major, uint r, uint c) {
  return col_major ? offset + c * stride + r : offset + r * stride + c;
}

// One load or store body: for each of the lane's ROWS row slots and every column (WIDTH),
// STATEMENT with the row cm_r, the column cm_c and the flat slot cm_s in scope.
#define cm_for_lane_elements(ROWS, WIDTH, STATEMENT)                    \
  {                                                                             \
    [[unroll]] for (uint cm_i = 0; cm_i < ROWS; ++cm_i) {                       \
      const uint cm_r = gl_SubgroupInvocationID + cm_i * CM_SG;                 \
      [[unroll]] for (uint cm_c = 0; cm_c < WIDTH; ++cm_c) {                    \
        const uint cm_s = cm_i * WIDTH + cm_c;                                  \
        STATEMENT;                                                              \
      }                                                                         \
    }                                                                           \
  }

#define cm_load_a(frag, ARRAY, offset, stride, col_major)                                                   \
  cm_for_lane_elements(CM_ROWS_M, CM_K,                                                               \
                       frag.v[cm_s] = float16_t(0.0);                                                      \
                       if (cm_r < CM_M) frag.v[cm_s] = float16_t(ARRAY[cm_element(offset, stride, col_major, cm_r, cm_c)]))
#define cm_load_b(frag, ARRAY, offset, stride, col_major)                                                   \
  cm_for_lane_elements(CM_ROWS_K, CM_N,                                                               \
                       frag.v[cm_s] = float16_t(0.0);                                                      \
                       if (cm_r < CM_K) frag.v[cm_s] = float16_t(ARRAY[cm_element(offset, stride, col_major, cm_r, cm_c)]))
#define cm_load_acc(frag, ARRAY, offset, stride, col_major)                                                 \
  cm_for_lane_elements(CM_ROWS_M, CM_N,                                                               \
                       frag.v[cm_s] = 0.0;                                                                  \
                       if (cm_r < CM_M) frag.v[cm_s] = float(ARRAY[cm_element(offset, stride, col_major, cm_r, cm_c)]))
#define cm_store_acc(frag, ARRAY, offset, stride, col_major) \
  cm_for_lane_elements(CM_ROWS_M, CM_N,                \
                       if (cm_r < CM_M) ARRAY[cm_element(offset, stride, col_major, cm_r, cm_c)] = frag.v[cm_s])

void cm_mul_add(inout CmAcc c, CmA a, CmB b) {
  [[unroll]] for (uint k = 0; k < CM_K; ++k)
    [[unroll]] for (uint n = 0; n < CM_N; ++n) {
      // B's row k is lane k % CM_SG's row slot k / CM_SG.
      const float bkn = subgroupShuffle(float(b.v[(k / CM_SG) * CM_N + n]), k % CM_SG);
      [[unroll]] for (uint i = 0; i < CM_ROWS_M; ++i) c.v[i * CM_N + n] = fma(float(a.v[i * CM_K + k]), bkn, c.v[i * CM_N + n]);
    }
}
void cm_acc_scale(inout CmAcc c, float s) {
  [[unroll]] for (uint e = 0; e < CM_ROWS_M * CM_N; ++e) c.v[e] *= s;
}
void cm_acc_add(inout CmAcc c, CmAcc d) {
  [[unroll]] for (uint e = 0; e < CM_ROWS_M * CM_N; ++e) c.v[e] += d.v[e];
}

#define cm_acc_apply(frag, FUNC)                                                          \
  {                                                                                       \
    [[unroll]] for (uint cm_e = 0; cm_e < CM_ROWS_M * CM_N; ++cm_e) frag.v[cm_e] = FUNC(frag.v[cm_e]); \
  }
#endif
