// The loop shape Mesa 22.3's llvmpipe emits for one 8-lane global load (per active lane:
// store the result vector to the stack, store the loaded scalar into it, reload the vector,
// so the reload cannot be forwarded from the narrow store), against the same loads with
// constant lane indices (what an unrolled gather compiles to). Thread CPU time, converted
// to cycles by a dependent imul chain (3 cycles per imul on Zen 3 and recent Intel).
#include <immintrin.h>
#include <stdint.h>
#include <stdio.h>
#include <time.h>
uint64_t data[1 << 16];
static double now() { struct timespec t; clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t); return t.tv_sec + 1e-9 * t.tv_nsec; }
__attribute__((noinline)) __m256i looped(__m256i offs, int n, int active) {
  __m256i acc = _mm256_setzero_si256();
  for (int r = 0; r < n; ++r) {
    __attribute__((aligned(32))) uint32_t off[8];
    __attribute__((aligned(32))) uint64_t res[8];
    _mm256_store_si256((__m256i*)off, offs);
    __m256i v0 = _mm256_setzero_si256(), v1 = v0;
    for (int l = 0; l < 8; ++l) {
      if (!((active >> l) & 1)) continue;
      _mm256_store_si256((__m256i*)res, v0);
      _mm256_store_si256((__m256i*)(res + 4), v1);
      __asm__ volatile("" ::: "memory");
      res[l] = data[off[l] & 0xffff];
      __asm__ volatile("" ::: "memory");
      v0 = _mm256_load_si256((__m256i*)res);
      v1 = _mm256_load_si256((__m256i*)(res + 4));
    }
    acc = _mm256_add_epi64(acc, _mm256_add_epi64(v0, v1));
    offs = _mm256_add_epi32(offs, _mm256_set1_epi32(1));
  }
  return acc;
}
__attribute__((noinline)) __m256i unrolled(__m256i offs, int n) {
  __m256i acc = _mm256_setzero_si256();
  for (int r = 0; r < n; ++r) {
    __m256i o = _mm256_and_si256(offs, _mm256_set1_epi32(0xffff));
    __m128i lo = _mm256_castsi256_si128(o), hi = _mm256_extracti128_si256(o, 1);
    __m256i v0 = _mm256_set_epi64x(data[_mm_extract_epi32(lo, 3)], data[_mm_extract_epi32(lo, 2)], data[_mm_extract_epi32(lo, 1)], data[_mm_cvtsi128_si32(lo)]);
    __m256i v1 = _mm256_set_epi64x(data[_mm_extract_epi32(hi, 3)], data[_mm_extract_epi32(hi, 2)], data[_mm_extract_epi32(hi, 1)], data[_mm_cvtsi128_si32(hi)]);
    acc = _mm256_add_epi64(acc, _mm256_add_epi64(v0, v1));
    offs = _mm256_add_epi32(offs, _mm256_set1_epi32(1));
  }
  return acc;
}
__attribute__((noinline)) uint64_t imul_chain(uint64_t x, int n) {
  for (int i = 0; i < n; ++i) __asm__ volatile("imul %0, %0" : "+r"(x));
  return x;
}
int main() {
  for (int i = 0; i < (1 << 16); ++i) data[i] = i * 2654435761u;
  __m256i offs = _mm256_setr_epi32(0, 512, 1024, 1536, 2048, 2560, 3072, 3584);
  const int n = 2000000;
  for (int rep = 0; rep < 5; ++rep) {
    double t0 = now(); uint64_t z = imul_chain(3, 30000000); double t1 = now();
    double ns_per_cycle = (t1 - t0) * 1e9 / (3.0 * 30000000);
    __m256i a = looped(offs, n, 0xff); double t2 = now();
    __m256i b = looped(offs, n, 0x01); double t3 = now();
    __m256i c = unrolled(offs, n); double t4 = now();
    double k = 1e9 / ns_per_cycle / n;
    printf("%.2f GHz; cycles per 8-lane 64-bit load: looped, 8 lanes active %.1f; looped, 1 lane %.1f; unrolled %.1f  [%lld]\n",
           1 / ns_per_cycle, (t2 - t1) * k, (t3 - t2) * k, (t4 - t3) * k,
           (long long)(z + _mm256_extract_epi64(a, 0) + _mm256_extract_epi64(b, 0) + _mm256_extract_epi64(c, 0)));
  }
}
