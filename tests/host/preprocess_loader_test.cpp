// The official loader's geometry and its second (snap-to-14) resize, against
// ../shared/golden/preprocess.safetensors; the float conversion bit for bit.
#include <gtest/gtest.h>

#include <cstring>

#include "engine/preprocess/official_loader.hpp"
#include "tests/host/preprocess_golden_cases.hpp"

namespace longstream::preprocess {
namespace {

using testing::golden_rgb;
using testing::image_diff;
using testing::preprocess_cases;

TEST(PreprocessLoader, GoldenCasesCoverElevenImages) {
  EXPECT_EQ(preprocess_cases().size(), 11u);
}

TEST(PreprocessLoader, GeometryMatchesEveryGoldenCase) {
  for (const auto& c : preprocess_cases()) {
    SCOPED_TRACE(c.name);
    const LoaderGeometry g = official_loader_geometry(c.oriented_w, c.oriented_h);
    EXPECT_EQ(g.long_side_width, c.long_w);
    EXPECT_EQ(g.long_side_height, c.long_h);
    EXPECT_EQ(filter_name(g.long_side_filter), c.long_filter);
    EXPECT_EQ(g.final_width, c.final_w);
    EXPECT_EQ(g.final_height, c.final_h);
    EXPECT_FALSE(g.square);
    // The stored tensors have the sizes the metadata claims.
    const RgbImage long_side = golden_rgb(c.name + "/resized_long_side_u8");
    const RgbImage final_rgb = golden_rgb(c.name + "/resized_final_u8");
    EXPECT_EQ(long_side.width, c.long_w);
    EXPECT_EQ(long_side.height, c.long_h);
    EXPECT_EQ(final_rgb.width, c.final_w);
    EXPECT_EQ(final_rgb.height, c.final_h);
  }
}

TEST(PreprocessLoader, SnapToPatchesIsBitExactForEveryGoldenCase) {
  for (const auto& c : preprocess_cases()) {
    SCOPED_TRACE(c.name);
    const LoaderGeometry g = official_loader_geometry(c.oriented_w, c.oriented_h);
    const RgbImage out = snap_to_patches(golden_rgb(c.name + "/resized_long_side_u8"), g);
    const auto diff = image_diff(out, golden_rgb(c.name + "/resized_final_u8"));
    EXPECT_EQ(diff.differing, 0u) << "max |diff| " << diff.max_abs;
  }
}

TEST(PreprocessLoader, ExactSizeInputIsNotResampled) {
  const LoaderGeometry g = official_loader_geometry(518, 392);
  EXPECT_FALSE(g.long_side_resampled);
  EXPECT_FALSE(g.final_resampled);
  const RgbImage in = golden_rgb("exact_518/resized_long_side_u8");
  EXPECT_EQ(official_resize(in), golden_rgb("exact_518/resized_final_u8"));
  EXPECT_EQ(official_resize(in), in);
}

TEST(PreprocessLoader, FloatConversionIsBitExactForKitti) {
  const RgbImage final_rgb = golden_rgb("kitti_like/resized_final_u8");
  const std::vector<float> ours = to_model_input_chw(final_rgb);
  const auto& golden = testing::golden_file(testing::kPreprocessGolden).tensor("kitti_like/image");
  ASSERT_EQ(golden.dtype, weights::DType::F32);
  ASSERT_EQ(golden.shape, (std::vector<int64_t>{3, 154, 518}));
  ASSERT_EQ(golden.nbytes, ours.size() * sizeof(float));
  size_t differing = 0;
  for (size_t i = 0; i < ours.size(); ++i) {
    float ref;
    std::memcpy(&ref, golden.data + i * sizeof(float), sizeof(float));
    uint32_t a, b;
    std::memcpy(&a, &ours[i], 4);
    std::memcpy(&b, &ref, 4);
    if (a != b) ++differing;
  }
  EXPECT_EQ(differing, 0u);
}

TEST(PreprocessLoader, FloatSequenceDiffersFromPlainDivisionByAnUlp) {
  // Spec section 2.7: the three-step sequence is not x / 255 for some small x.
  int differ = 0;
  for (int x = 0; x < 256; ++x) {
    const float seq = model_input_value(static_cast<uint8_t>(x));
    const float plain = static_cast<float>(x) / 255.0f;
    EXPECT_LE(std::abs(seq - plain), 1.5e-8f) << x;
    if (seq != plain) ++differ;
    if (x > 63) {
      EXPECT_EQ(seq, plain) << x;
    }
  }
  EXPECT_GT(differ, 0);
  EXPECT_EQ(model_input_value(0), 0.0f);
  EXPECT_EQ(model_input_value(255), 1.0f);
}

TEST(PreprocessLoader, ChwLayoutIsPlanarRgb) {
  RgbImage img(2, 1);
  const uint8_t px[] = {10, 20, 30, 40, 50, 60};
  std::memcpy(img.pixels.data(), px, 6);
  const auto chw = to_model_input_chw(img);
  ASSERT_EQ(chw.size(), 6u);
  EXPECT_EQ(chw[0], model_input_value(10));
  EXPECT_EQ(chw[1], model_input_value(40));
  EXPECT_EQ(chw[2], model_input_value(20));
  EXPECT_EQ(chw[3], model_input_value(50));
  EXPECT_EQ(chw[4], model_input_value(30));
  EXPECT_EQ(chw[5], model_input_value(60));
  std::vector<float> wrong(5);
  EXPECT_THROW(to_model_input_chw(img, wrong), PreprocessError);
}

struct GeometryExample {
  int w, h, long_w, long_h, final_w, final_h;
  ResampleFilter filter;
};

TEST(PreprocessLoader, SpecExamples) {
  // ../shared/docs/longstream-model.md section 2.5.
  const GeometryExample examples[] = {
      {1241, 376, 518, 157, 518, 154, ResampleFilter::Lanczos},
      {1242, 375, 518, 156, 518, 154, ResampleFilter::Lanczos},
      {640, 480, 518, 388, 518, 378, ResampleFilter::Lanczos},  // 388.5 rounds to even
      {1280, 980, 518, 397, 518, 392, ResampleFilter::Lanczos},
      {320, 240, 518, 388, 518, 378, ResampleFilter::Bicubic},
      {518, 392, 518, 392, 518, 392, ResampleFilter::Bicubic},  // S0 == 518: BICUBIC, unchanged
      {480, 640, 388, 518, 378, 518, ResampleFilter::Lanczos},
  };
  for (const auto& e : examples) {
    SCOPED_TRACE(std::to_string(e.w) + "x" + std::to_string(e.h));
    const LoaderGeometry g = official_loader_geometry(e.w, e.h);
    EXPECT_EQ(g.long_side_width, e.long_w);
    EXPECT_EQ(g.long_side_height, e.long_h);
    EXPECT_EQ(g.final_width, e.final_w);
    EXPECT_EQ(g.final_height, e.final_h);
    EXPECT_EQ(g.long_side_filter, e.filter);
  }
  EXPECT_EQ(official_loader_geometry(1241, 376).patches_x(), 37);
  EXPECT_EQ(official_loader_geometry(1241, 376).patches_y(), 11);
}

TEST(PreprocessLoader, HalfToEvenRoundingBothWays) {
  // Python's round() sends ties to the even neighbour, up or down.
  const LoaderGeometry up = official_loader_geometry(400, 100, 70);  // 17.5 -> 18
  EXPECT_EQ(up.long_side_width, 70);
  EXPECT_EQ(up.long_side_height, 18);
  const LoaderGeometry down = official_loader_geometry(640, 480);  // 388.5 -> 388
  EXPECT_EQ(down.long_side_height, 388);
}

TEST(PreprocessLoader, SquareImagesStaySquare) {
  for (int side : {518, 1000, 300, 4000}) {
    SCOPED_TRACE(side);
    const LoaderGeometry g = official_loader_geometry(side, side);
    EXPECT_TRUE(g.square);
    EXPECT_EQ(g.long_side_width, 518);
    EXPECT_EQ(g.long_side_height, 518);
    EXPECT_EQ(g.final_width, 518);
    EXPECT_EQ(g.final_height, 518);
    EXPECT_FALSE(g.final_resampled);
  }
  // A nearly square source that rounds to a square (1036 * 518 / 1037 = 517.50048).
  const LoaderGeometry near = official_loader_geometry(1037, 1036);
  EXPECT_TRUE(near.square);
  EXPECT_EQ(near.final_height, 518);
  // Other sizes snap both sides with the width rule: 512 -> 504 x 504.
  const LoaderGeometry g512 = official_loader_geometry(800, 800, 512);
  EXPECT_EQ(g512.final_width, 504);
  EXPECT_EQ(g512.final_height, 504);
}

TEST(PreprocessLoader, OtherSizesUseTheSameFormula) {
  // --size 224 uses the general formula (the official 224 branch is not reproduced).
  const LoaderGeometry g = official_loader_geometry(1241, 376, 224);
  EXPECT_EQ(g.long_side_width, 224);
  EXPECT_EQ(g.long_side_height, 68);  // 67.87
  EXPECT_EQ(g.final_width, 224);
  EXPECT_EQ(g.final_height, 56);
  // A size that is not a multiple of 14 squashes both axes: 512 -> 504.
  const LoaderGeometry h = official_loader_geometry(1920, 1080, 512);
  EXPECT_EQ(h.long_side_width, 512);
  EXPECT_EQ(h.long_side_height, 288);
  EXPECT_EQ(h.final_width, 504);
  EXPECT_EQ(h.final_height, 280);
  // Upscaling: the long side grows, so BICUBIC.
  EXPECT_EQ(official_loader_geometry(640, 480, 1036).long_side_filter, ResampleFilter::Bicubic);
  EXPECT_EQ(official_loader_geometry(640, 480, 1036).final_width, 1036);
}

TEST(PreprocessLoader, TooSmallInputsAreErrors) {
  EXPECT_THROW(official_loader_geometry(0, 10), PreprocessError);
  EXPECT_THROW(official_loader_geometry(10, -1), PreprocessError);
  EXPECT_THROW(official_loader_geometry(2000, 40), PreprocessError);  // 518 x 10
  EXPECT_THROW(official_loader_geometry(40, 2000), PreprocessError);
  EXPECT_THROW(official_loader_geometry(640, 480, 13), PreprocessError);
  EXPECT_NO_THROW(official_loader_geometry(2000, 56));  // 518 x 14.5 -> 14
  try {
    official_loader_geometry(2000, 40);
    FAIL();
  } catch (const PreprocessError& e) {
    EXPECT_NE(std::string(e.what()).find("2000x40"), std::string::npos) << e.what();
  }
  // Tiny sources are upscaled, so they are fine as long as the aspect ratio allows it.
  const LoaderGeometry tiny = official_loader_geometry(4, 3);
  EXPECT_EQ(tiny.final_width, 518);
  EXPECT_EQ(tiny.final_height, 378);
}

TEST(PreprocessLoader, StagesRejectMismatchedImages) {
  const LoaderGeometry g = official_loader_geometry(1241, 376);
  EXPECT_THROW(resize_long_side(RgbImage(100, 100), g), PreprocessError);
  EXPECT_THROW(snap_to_patches(RgbImage(100, 100), g), PreprocessError);
}

}  // namespace
}  // namespace longstream::preprocess
