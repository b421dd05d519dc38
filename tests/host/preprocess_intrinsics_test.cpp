// Known intrinsics through the official preprocessing (long-side resize, then the squash
// to multiples of 14; no crop): hand computations on awkward sizes, and a check against
// the resampler itself (a blob's centroid lands where the mapped coordinates say).
#include <gtest/gtest.h>

#include <cmath>

#include "engine/preprocess/intrinsics_mapping.hpp"
#include "engine/preprocess/official_loader.hpp"

namespace {

using namespace longstream;

struct Case {
  int w0, h0;    // original
  int w2, h2;    // model input (hand-computed loader geometry)
  pose::Intrinsics given, expected;  // expected: fx sx, fy sy, (c + 0.5) s - 0.5 by hand
};

// sx = w2 / w0, sy = h2 / h0, evaluated by hand (python3 as a calculator).
const Case kCases[] = {
    // KITTI odometry 00 P2: landscape, shrinking, only the height squashed (157 -> 154).
    {1241, 376, 518, 154, {718.856f, 718.856f, 607.1928f, 185.2157f},
     {300.0543174858985f, 294.42506382978723f, 253.15420660757457f, 75.5644090425532f}},
    // Odd sizes: 1001x667 -> 518x345 -> 518x336.
    {1001, 667, 518, 336, {900.f, 905.f, 500.f, 333.f}, {465.73426573426576f, 455.89205397301345f, 258.5f, 167.5f}},
    // Portrait: 480x640 -> 388x518 (388.5 rounds to even) -> 378x518.
    {480, 640, 378, 518, {500.f, 510.f, 239.5f, 319.5f}, {393.75f, 412.78125f, 188.5f, 258.5f}},
    // Upscaling: 200x150 -> 518x388 -> 518x378.
    {200, 150, 518, 378, {160.f, 160.f, 99.5f, 74.5f}, {414.4f, 403.2f, 258.5f, 188.5f}},
};

TEST(PreprocessIntrinsics, MapsThroughResizeAndSquashAsComputedByHand) {
  for (const auto& c : kCases) {
    const auto g = preprocess::official_loader_geometry(c.w0, c.h0);
    ASSERT_EQ(g.final_width, c.w2) << c.w0 << "x" << c.h0;
    ASSERT_EQ(g.final_height, c.h2) << c.w0 << "x" << c.h0;
    const auto k = preprocess::intrinsics_to_model_pixels(c.given, c.w0, c.h0, c.w2, c.h2);
    EXPECT_FLOAT_EQ(k.fx, c.expected.fx) << c.w0 << "x" << c.h0;
    EXPECT_FLOAT_EQ(k.fy, c.expected.fy) << c.w0 << "x" << c.h0;
    EXPECT_FLOAT_EQ(k.cx, c.expected.cx) << c.w0 << "x" << c.h0;
    EXPECT_FLOAT_EQ(k.cy, c.expected.cy) << c.w0 << "x" << c.h0;
  }
}

TEST(PreprocessIntrinsics, ImageCentreAndCornersMapToCentreAndCorners) {
  // OpenCV convention: the image spans [-0.5, W - 0.5]; its centre is (W - 1) / 2.
  const auto centre = preprocess::intrinsics_to_model_pixels({100, 100, 500.f, 333.f}, 1001, 667, 518, 336);
  EXPECT_FLOAT_EQ(centre.cx, (518 - 1) / 2.0f);
  EXPECT_FLOAT_EQ(centre.cy, (336 - 1) / 2.0f);
  const auto corner = preprocess::intrinsics_to_model_pixels({100, 100, -0.5f, 666.5f}, 1001, 667, 518, 336);
  EXPECT_FLOAT_EQ(corner.cx, -0.5f);
  EXPECT_FLOAT_EQ(corner.cy, 335.5f);
}

// A bright Gaussian blob at (x0, y0) in the original: after both official resizes its
// intensity centroid sits at the mapped coordinate (the resampler agrees with the map).
TEST(PreprocessIntrinsics, ResampledBlobCentroidLandsOnTheMappedPoint) {
  struct Blob {
    int w, h;
    double x0, y0;
  };
  for (const Blob b : {Blob{1001, 667, 380.3, 251.7}, Blob{200, 150, 61.2, 90.6 - 30}, Blob{480, 640, 300.5, 200.25}}) {
    preprocess::RgbImage img;
    img.width = b.w;
    img.height = b.h;
    img.pixels.assign(size_t(b.w) * size_t(b.h) * 3, 0);
    const double sigma = 0.02 * std::max(b.w, b.h);
    for (int y = 0; y < b.h; ++y)
      for (int x = 0; x < b.w; ++x) {
        const double r2 = ((x - b.x0) * (x - b.x0) + (y - b.y0) * (y - b.y0)) / (sigma * sigma);
        const auto v = uint8_t(std::lround(250 * std::exp(-0.5 * r2)));
        for (int c = 0; c < 3; ++c) img.pixels[(size_t(y) * size_t(b.w) + size_t(x)) * 3 + size_t(c)] = v;
      }
    const auto out = preprocess::official_resize(img);
    double sum = 0, sx = 0, sy = 0;
    for (int y = 0; y < out.height; ++y)
      for (int x = 0; x < out.width; ++x) {
        const double v = out.pixels[(size_t(y) * size_t(out.width) + size_t(x)) * 3];
        sum += v;
        sx += v * x;
        sy += v * y;
      }
    const auto k = preprocess::intrinsics_to_model_pixels({1, 1, float(b.x0), float(b.y0)}, b.w, b.h, out.width,
                                                          out.height);
    EXPECT_NEAR(sx / sum, k.cx, 0.05) << b.w << "x" << b.h;
    EXPECT_NEAR(sy / sum, k.cy, 0.05) << b.w << "x" << b.h;
  }
}

TEST(PreprocessIntrinsics, ImpossibleValuesAreNamed) {
  EXPECT_EQ(preprocess::invalid_intrinsics({700, 700, 620, 187}, 1241, 376), "");
  EXPECT_NE(preprocess::invalid_intrinsics({0, 700, 620, 187}, 1241, 376).find("positive"), std::string::npos);
  EXPECT_NE(preprocess::invalid_intrinsics({-5, 700, 620, 187}, 1241, 376).find("positive"), std::string::npos);
  EXPECT_NE(preprocess::invalid_intrinsics({NAN, 700, 620, 187}, 1241, 376).find("positive"), std::string::npos);
  EXPECT_NE(preprocess::invalid_intrinsics({700, 100, 620, 187}, 1241, 376).find("factor of 4"), std::string::npos);
  EXPECT_NE(preprocess::invalid_intrinsics({700, 700, 1300, 187}, 1241, 376).find("outside"), std::string::npos);
  EXPECT_NE(preprocess::invalid_intrinsics({700, 700, 620, -3}, 1241, 376).find("outside"), std::string::npos);
  EXPECT_EQ(preprocess::invalid_intrinsics({700, 700, -0.5f, 375.5f}, 1241, 376), "");  // the edges are inside
  EXPECT_THROW(preprocess::intrinsics_to_model_pixels({1, 1, 0, 0}, 0, 10, 14, 14), std::invalid_argument);
}

}  // namespace
