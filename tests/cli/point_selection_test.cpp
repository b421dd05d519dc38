// The one place that chooses points (masks, confidence threshold, per-frame percentile)
// and the --masks files: values by hand, exactly the masked pixels removed, and the
// official sky_masks/ naming, sizes and errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/sources/frame_masks.hpp"
#include "io/formats/point_selection.hpp"
#include "tests/support/golden.hpp"

namespace {

namespace fs = std::filesystem;
using namespace longstream;

TEST(PointSelection, LinearPercentileMatchesNumPyByHand) {
  // np.percentile values worked by hand: position (n - 1) p / 100, linear in between.
  EXPECT_DOUBLE_EQ(io::linear_percentile({4, 1, 3, 2}, 30), 1.9);
  EXPECT_DOUBLE_EQ(io::linear_percentile({5, 1, 3}, 50), 3);
  EXPECT_DOUBLE_EQ(io::linear_percentile({10, 9, 8, 7, 6, 5, 4, 3, 2, 1}, 25), 3.25);
  EXPECT_DOUBLE_EQ(io::linear_percentile({7, 2}, 90), 6.5);
  EXPECT_DOUBLE_EQ(io::linear_percentile({7, 2}, 100), 7);
  EXPECT_DOUBLE_EQ(io::linear_percentile({7, 2}, 0), 2);
  EXPECT_THROW(io::linear_percentile({}, 50), std::invalid_argument);
}

TEST(PointSelection, MaskRemovesExactlyTheMaskedPixels) {
  const size_t n = 12;
  const std::vector<uint8_t> mask = {1, 0, 1, 1, 0, 0, 1, 1, 1, 0, 1, 1};
  const auto keep = io::select_points(io::PointFilter{}, {}, mask, n);
  EXPECT_EQ(keep, mask);
  EXPECT_EQ(io::select_points(io::PointFilter{}, {}, {}, 3), (std::vector<uint8_t>{1, 1, 1}));
  EXPECT_THROW(io::select_points(io::PointFilter{}, {}, mask, 5), std::invalid_argument);
}

TEST(PointSelection, ThresholdAndPercentileOverTheMaskedCandidates) {
  const std::vector<float> conf = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  io::PointFilter abs;
  abs.min_confidence = 4.5f;
  EXPECT_EQ(io::select_points(abs, conf, {}, 10), (std::vector<uint8_t>{0, 0, 0, 0, 1, 1, 1, 1, 1, 1}));
  // Percentile 50 of the candidates {1, 3, 5, 7, 9} (even pixels masked out) is 5.
  const std::vector<uint8_t> odd = {1, 0, 1, 0, 1, 0, 1, 0, 1, 0};
  io::PointFilter pct;
  pct.percentile = 50;
  EXPECT_EQ(io::select_points(pct, conf, odd, 10), (std::vector<uint8_t>{0, 0, 0, 0, 1, 0, 1, 0, 1, 0}));
  // Both: the larger threshold wins (7.5 > the median 5.5 of all ten).
  pct.min_confidence = 7.5f;
  EXPECT_EQ(io::select_points(pct, conf, {}, 10), (std::vector<uint8_t>{0, 0, 0, 0, 0, 0, 0, 1, 1, 1}));
  // NaN confidences never pass and do not take part in the percentile.
  io::PointFilter p25;
  p25.percentile = 25;
  const std::vector<float> with_nan = {NAN, 1, 2, 3, 4, 5};
  EXPECT_EQ(io::select_points(p25, with_nan, {}, 6), (std::vector<uint8_t>{0, 0, 1, 1, 1, 1}));  // 2.0
  EXPECT_THROW(io::select_points(p25, {}, {}, 6), std::invalid_argument);  // needs the confidences
}

TEST(FrameMasks, NearestResizeAsOpenCv) {
  // 2x2 -> 4x3: source pixel floor(x * 2 / 4), floor(y * 2 / 3).
  const auto r = io::resize_mask_nearest({1, 0, 0, 1}, 2, 2, 4, 3);
  EXPECT_EQ(r, (std::vector<uint8_t>{1, 1, 0, 0, 1, 1, 0, 0, 0, 0, 1, 1}));
  cv::Mat src(2, 2, CV_8U), dst;
  src.at<uint8_t>(0, 0) = 1, src.at<uint8_t>(0, 1) = 0, src.at<uint8_t>(1, 0) = 0, src.at<uint8_t>(1, 1) = 1;
  cv::resize(src, dst, cv::Size(4, 3), 0, 0, cv::INTER_NEAREST);
  EXPECT_EQ(std::vector<uint8_t>(dst.data, dst.data + 12), r);
}

TEST(FrameMasks, OfficialNamingSizesAndErrors) {
  const std::string dir = longstream::testing::temp_dir("frame_masks");
  fs::create_directories(dir + "/masks");
  cv::Mat model(2, 3, CV_8U, cv::Scalar(255));
  model.at<uint8_t>(1, 2) = 0;
  cv::imwrite(dir + "/masks/seq01__img_7.png", model);  // official sky_masks/ naming
  const io::FrameMasks masks(dir + "/masks");
  EXPECT_EQ(masks.find("seq01/img_7.jpg"), dir + "/masks/seq01__img_7.png");
  EXPECT_EQ(masks.load("seq01/img_7.jpg", 30, 20, 3, 2), (std::vector<uint8_t>{1, 1, 1, 1, 1, 0}));
  // Original size 6x4: resized by nearest neighbour to the model's 3x2.
  cv::Mat original(4, 6, CV_8U, cv::Scalar(0));
  original.at<uint8_t>(2, 4) = 9;
  cv::imwrite(dir + "/masks/img_8.png", original);
  EXPECT_EQ(masks.load("seq01/img_8.png", 6, 4, 3, 2), (std::vector<uint8_t>{0, 0, 0, 0, 0, 1}));
  // Wrong size, missing file, not a folder: one clear error each.
  try {
    masks.load("seq01/img_8.png", 60, 40, 3, 2);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("is 6x4; expected the image's size 60x40 or the model input's 3x2"),
              std::string::npos)
        << e.what();
  }
  try {
    masks.load("seq01/img_9.png", 6, 4, 3, 2);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no mask for seq01/img_9.png"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("seq01__img_9.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::FrameMasks(dir + "/nothing"), std::runtime_error);
}

}  // namespace
