// From the original golden image files (../shared/golden/preprocess/) through OpenCV
// decoding and the official-loader preprocessing, against preprocess.safetensors.
// PNG cases are bit-exact. JPEG cases go through OpenCV's libjpeg instead of Pillow's;
// with Debian 12's libjpeg-turbo 2.1.5 both decode identically (measured: 0 differing
// bytes), but another libjpeg build may differ by a few levels, so JPEG is held to a
// bound (docs/preprocessing.md).
#include <gtest/gtest.h>

#include <cstring>

#include "io/sources/frame_source.hpp"
#include "io/sources/image_decode.hpp"
#include "tests/host/preprocess_golden_cases.hpp"

namespace longstream::cli {
namespace {

using preprocess::RgbImage;
using testing::golden_path;
using testing::golden_rgb;
using testing::image_diff;
using testing::preprocess_cases;

// Largest per-byte difference accepted for JPEG-sourced cases, and the mean.
constexpr int kJpegMaxLevels = 4;
constexpr double kJpegMeanLevels = 0.5;

bool is_jpeg_case(const testing::PreprocessCase& c) {
  return c.file.ends_with(".jpg") || c.file.ends_with(".jpeg");
}

TEST(FrameSourceGolden, DecodedSizesFollowExifOrientation) {
  for (const auto& c : preprocess_cases()) {
    SCOPED_TRACE(c.name);
    const RgbImage img = io::decode_image_file(golden_path(c.file));
    EXPECT_EQ(img.width, c.oriented_w);
    EXPECT_EQ(img.height, c.oriented_h);
    if (c.exif_orientation == 6) {
      EXPECT_EQ(img.width, c.stored_h);  // rotated by 90 degrees
      EXPECT_EQ(img.height, c.stored_w);
    }
  }
}

TEST(FrameSourceGolden, LongSideResizeFromTheFile) {
  for (const auto& c : preprocess_cases()) {
    SCOPED_TRACE(c.name + " (" + c.mode + ")");
    const RgbImage decoded = io::decode_image_file(golden_path(c.file));
    const auto g = preprocess::official_loader_geometry(decoded.width, decoded.height);
    const auto diff = image_diff(preprocess::resize_long_side(decoded, g), golden_rgb(c.name + "/resized_long_side_u8"));
    ::testing::Test::RecordProperty(c.name + "_long_side_max_abs", diff.max_abs);
    if (is_jpeg_case(c)) {
      EXPECT_LE(diff.max_abs, kJpegMaxLevels) << diff.differing << " bytes differ";
      EXPECT_LE(diff.mean_abs, kJpegMeanLevels);
      std::printf("[ JPEG     ] %s long-side stage: %zu bytes differ, max %d, mean %.4f levels\n", c.name.c_str(),
                  diff.differing, diff.max_abs, diff.mean_abs);
    } else {
      EXPECT_EQ(diff.differing, 0u) << "max |diff| " << diff.max_abs;
    }
  }
}

TEST(FrameSourceGolden, WholePipelineFromTheFile) {
  for (const auto& c : preprocess_cases()) {
    SCOPED_TRACE(c.name);
    const io::Frame f = io::load_image_frame(golden_path(c.file), 518);
    EXPECT_EQ(f.source_width, c.oriented_w);
    EXPECT_EQ(f.source_height, c.oriented_h);
    EXPECT_EQ(f.name, c.name);
    const auto diff = image_diff(f.rgb, golden_rgb(c.name + "/resized_final_u8"));
    if (is_jpeg_case(c)) {
      EXPECT_LE(diff.max_abs, kJpegMaxLevels);
      EXPECT_LE(diff.mean_abs, kJpegMeanLevels);
      std::printf("[ JPEG     ] %s final stage: %zu bytes differ, max %d, mean %.4f levels\n", c.name.c_str(),
                  diff.differing, diff.max_abs, diff.mean_abs);
    } else {
      EXPECT_EQ(diff.differing, 0u) << "max |diff| " << diff.max_abs;
    }
    EXPECT_EQ(f.chw, preprocess::to_model_input_chw(f.rgb));
  }
}

TEST(FrameSourceGolden, KittiFloatInputIsBitExactFromThePng) {
  const io::Frame f = io::load_image_frame(golden_path("preprocess/kitti_like.png"), 518);
  const auto& golden = testing::golden_file(testing::kPreprocessGolden).tensor("kitti_like/image");
  ASSERT_EQ(golden.nbytes, f.chw.size() * sizeof(float));
  EXPECT_EQ(std::memcmp(golden.data, f.chw.data(), golden.nbytes), 0);
}

}  // namespace
}  // namespace longstream::cli
