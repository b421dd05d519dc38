// Pillow 9.4 resampling re-implementation: small cases whose expected bytes were
// produced by Pillow 9.4.0 (Image.resize on the pattern below), and kernel invariants.
// The large golden images are tested in preprocess_loader_test.cpp and, from the
// decoded files, in tests/cli/frame_source_golden_test.cpp.
#include <gtest/gtest.h>

#include <numeric>

#include "engine/preprocess/pil_resample.hpp"

namespace longstream::preprocess {
namespace {

// Hard edges and wrap-arounds so the negative lobes overshoot and the clamp matters.
RgbImage pattern(int w, int h) {
  RgbImage img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      uint8_t* p = img.at(x, y);
      p[0] = static_cast<uint8_t>((x * 37 + y * 91) % 256);
      p[1] = static_cast<uint8_t>((x * x * 13 + y * 7) % 256);
      p[2] = (x + y) % 3 == 0 ? 255 : 0;
    }
  return img;
}

struct PillowCase {
  int w, h, out_w, out_h;
  ResampleFilter filter;
  std::vector<uint8_t> expected;  // Pillow 9.4.0 output bytes
};

std::vector<PillowCase> pillow_cases() {
  using F = ResampleFilter;
  return {
      {7, 5, 4, 3, F::Lanczos, {56, 3, 68, 125, 68, 101, 165, 158, 63, 124, 151, 121, 147, 15, 99, 82, 80, 73,
                                119, 170, 102, 134, 163, 57, 77, 27, 64, 152, 92, 102, 104, 182, 63, 131, 175, 122}},
      {7, 5, 4, 3, F::Bicubic, {55, 5, 76, 120, 65, 100, 166, 160, 61, 132, 152, 125, 145, 17, 97, 83, 77, 71,
                                117, 172, 104, 133, 164, 56, 83, 29, 62, 151, 89, 107, 106, 184, 58, 127, 176, 123}},
      {5, 4, 9, 6, F::Bicubic,
       {0,   0,   255, 3,   2,   197, 27,  10,  21,  47,  27,  0,   68,  52,  0,   89,  85,  166, 109, 127, 255,
        133, 185, 84,  145, 215, 0,   36,  2,   135, 46,  5,   93,  70,  13,  0,   97,  30,  56,  127, 55,  135,
        148, 88,  152, 168, 130, 129, 192, 188, 31,  204, 218, 0,   106, 7,   0,   119, 10,  0,   144, 18,  31,
        148, 35,  138, 149, 60,  239, 169, 93,  105, 190, 135, 0,   214, 193, 19,  226, 223, 34,  179, 12,  0,
        199, 15,  61,  225, 23,  229, 132, 40,  169, 16,  65,  34,  24,  98,  5,   57,  140, 2,   81,  198, 168,
        93,  228, 239, 97,  17,  135, 114, 20,  140, 139, 28,  141, 95,  45,  79,  38,  70,  0,   52,  103, 79,
        79,  145, 141, 103, 203, 140, 115, 233, 135, 3,   20,  255, 15,  23,  192, 38,  31,  5,   66,  48,  0,
        97,  73,  0,   119, 106, 174, 138, 148, 255, 162, 206, 72,  174, 236, 0}},
      {5, 4, 9, 6, F::Lanczos,
       {0,   0,   255, 3,   1,   209, 27,  11,  41,  47,  27,  0,   61,  52,  0,   78,  78,  185, 103, 129, 255,
        127, 188, 100, 138, 216, 6,   28,  3,   151, 34,  4,   97,  58,  14,  0,   98,  30,  55,  133, 55,  140,
        154, 81,  183, 175, 132, 135, 199, 191, 27,  210, 219, 0,   115, 8,   0,   131, 9,   0,   154, 19,  37,
        156, 35,  170, 150, 60,  250, 164, 86,  110, 192, 137, 0,   216, 196, 19,  227, 224, 53,  180, 13,  0,
        218, 14,  56,  238, 24,  233, 136, 40,  206, 15,  65,  44,  16,  91,  0,   62,  142, 0,   84,  201, 172,
        92,  229, 251, 90,  18,  145, 116, 19,  156, 138, 29,  151, 92,  45,  85,  32,  70,  0,   40,  96,  89,
        76,  147, 156, 99,  206, 154, 109, 234, 139, 0,   21,  255, 5,   22,  196, 30,  32,  5,   69,  48,  0,
        104, 73,  7,   124, 99,  206, 145, 150, 255, 170, 209, 72,  181, 237, 0}},
      // Width unchanged: only the vertical pass runs.
      {6, 3, 6, 7, F::Lanczos,
       {0,   0,   255, 27,  12,  11,  54,  51,  0,   91,  116, 255, 128, 207, 11,  213, 68,  0,   6,   0,   230,
        43,  13,  0,   88,  52,  34,  125, 117, 230, 162, 208, 0,   166, 69,  34,  35,  3,   122, 72,  16,  0,
        144, 55,  167, 181, 120, 122, 218, 211, 0,   87,  72,  167, 91,  7,   0,   128, 20,  0,   165, 59,  255,
        202, 124, 0,   239, 215, 0,   20,  76,  255, 147, 11,  0,   184, 24,  122, 98,  63,  167, 135, 128, 0,
        172, 219, 122, 41,  80,  167, 176, 14,  0,   213, 27,  230, 19,  66,  34,  56,  131, 0,   93,  222, 230,
        97,  83,  34,  192, 15,  11,  229, 28,  255, 0,   67,  0,   9,   132, 11,  46,  223, 255, 131, 84,  0}},
  };
}

TEST(PreprocessResample, MatchesPillowOnSmallPatterns) {
  for (const auto& c : pillow_cases()) {
    SCOPED_TRACE(std::to_string(c.w) + "x" + std::to_string(c.h) + " -> " + std::to_string(c.out_w) + "x" +
                 std::to_string(c.out_h) + " " + filter_name(c.filter));
    const RgbImage out = pil_resize(pattern(c.w, c.h), c.out_w, c.out_h, c.filter);
    ASSERT_EQ(out.width, c.out_w);
    ASSERT_EQ(out.height, c.out_h);
    EXPECT_EQ(out.pixels, c.expected);
  }
}

TEST(PreprocessResample, SameSizeIsACopy) {
  const RgbImage src = pattern(9, 4);
  EXPECT_EQ(pil_resize(src, 9, 4, ResampleFilter::Lanczos), src);
  EXPECT_EQ(pil_resize(src, 9, 4, ResampleFilter::Bicubic), src);
}

TEST(PreprocessResample, ConstantImageStaysConstant) {
  // Weights are normalised, so a flat image survives any resize up to fixed-point error,
  // which the +2^21 rounding term absorbs.
  RgbImage flat(13, 11);
  for (size_t i = 0; i < flat.pixels.size(); ++i) flat.pixels[i] = static_cast<uint8_t>(i % 3 == 0 ? 200 : i % 3 == 1 ? 7 : 255);
  for (auto f : {ResampleFilter::Lanczos, ResampleFilter::Bicubic})
    for (auto [w, h] : {std::pair{5, 3}, std::pair{29, 17}, std::pair{13, 4}, std::pair{2, 11}}) {
      const RgbImage out = pil_resize(flat, w, h, f);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          EXPECT_EQ(out.at(x, y)[0], 200);
          EXPECT_EQ(out.at(x, y)[1], 7);
          EXPECT_EQ(out.at(x, y)[2], 255);
        }
    }
}

TEST(PreprocessResample, KernelShapeFollowsPillow) {
  // Shrinking 1241 -> 518 with LANCZOS: support 3 * 1241/518 = 7.19, ksize 2*8+1 = 17.
  const AxisKernel k = pil_axis_kernel(1241, 518, ResampleFilter::Lanczos);
  EXPECT_EQ(k.taps, 17);
  EXPECT_EQ(k.first.front(), 0);
  EXPECT_EQ(k.first.back() + k.count.back(), 1241);
  for (int i = 0; i < k.out_size; ++i) {
    ASSERT_LE(k.count[i], k.taps);
    const int64_t sum = std::accumulate(&k.weights[size_t(i) * k.taps], &k.weights[size_t(i) * k.taps] + k.taps, int64_t{0});
    EXPECT_NEAR(double(sum), double(1 << 22), double(k.taps)) << i;
  }
  // Upscaling 240 -> 388 with BICUBIC: the support stays 2 input pixels, ksize 5.
  const AxisKernel up = pil_axis_kernel(240, 388, ResampleFilter::Bicubic);
  EXPECT_EQ(up.taps, 5);
  EXPECT_EQ(up.count.front(), 2);  // centre 0.309: trunc(-1.19) = -1 -> 0, trunc(2.81) = 2
}

TEST(PreprocessResample, RejectsBadSizes) {
  EXPECT_THROW(pil_resize(RgbImage(), 4, 4, ResampleFilter::Lanczos), PreprocessError);
  EXPECT_THROW(pil_resize(pattern(4, 4), 0, 4, ResampleFilter::Lanczos), PreprocessError);
  EXPECT_THROW(pil_resize(pattern(4, 4), 4, -2, ResampleFilter::Bicubic), PreprocessError);
  EXPECT_THROW(pil_axis_kernel(0, 3, ResampleFilter::Bicubic), PreprocessError);
  EXPECT_THROW(RgbImage(-1, 2), PreprocessError);
}

}  // namespace
}  // namespace longstream::preprocess
