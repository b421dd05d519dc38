// cli/image_decode: the Pillow-compatible conversions and the errors for bad files.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "cli/image_decode.hpp"
#include "tests/cli/frame_source_test_files.hpp"
#include "tests/support/golden.hpp"

namespace longstream::cli {
namespace {

using namespace test_files;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const ImageDecodeError& e) {
    return e.what();
  }
  return "";
}

TEST(FrameSourceDecode, ColourPngIsRgbOrdered) {
  const std::string dir = testing::temp_dir("decode");
  write_image(dir + "/a.png", tagged_image(5, 3, 77));
  const auto img = decode_image_file(dir + "/a.png");
  ASSERT_EQ(img.width, 5);
  ASSERT_EQ(img.height, 3);
  EXPECT_EQ(img.at(4, 2)[0], 77);
  EXPECT_EQ(img.at(4, 2)[1], 255 - 77);
  EXPECT_EQ(img.at(4, 2)[2], 4);
}

TEST(FrameSourceDecode, GreyIsReplicatedAndAlphaDropped) {
  const std::string dir = testing::temp_dir("decode");
  cv::Mat grey(2, 3, CV_8UC1);
  for (int i = 0; i < 6; ++i) grey.data[i] = static_cast<uint8_t>(40 * i);
  write_image(dir + "/g.png", grey);
  const auto g = decode_image_file(dir + "/g.png");
  for (int i = 0; i < 6; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(g.pixels[3 * i + c], 40 * i);

  // Transparent pixels keep their colour: Pillow's convert("RGB") does not composite.
  cv::Mat bgra(1, 2, CV_8UC4);
  bgra.at<cv::Vec4b>(0, 0) = {10, 20, 30, 0};
  bgra.at<cv::Vec4b>(0, 1) = {200, 100, 50, 128};
  write_image(dir + "/a.png", bgra);
  const auto a = decode_image_file(dir + "/a.png");
  EXPECT_EQ(a.pixels, (std::vector<uint8_t>{30, 20, 10, 50, 100, 200}));
}

TEST(FrameSourceDecode, SixteenBitFollowsPillow) {
  const std::string dir = testing::temp_dir("decode");
  // Colour: Pillow keeps the high byte.
  cv::Mat rgb16(1, 1, CV_16UC3);
  rgb16.at<cv::Vec3w>(0, 0) = {0x1234, 0xABCD, 0x00FF};  // B, G, R
  write_image(dir + "/c16.png", rgb16);
  EXPECT_EQ(decode_image_file(dir + "/c16.png").pixels, (std::vector<uint8_t>{0x00, 0xAB, 0x12}));
  // Grey: Pillow opens mode I and clamps to 0..255 on convert("RGB").
  cv::Mat g16(1, 3, CV_16UC1);
  g16.at<uint16_t>(0, 0) = 7;
  g16.at<uint16_t>(0, 1) = 255;
  g16.at<uint16_t>(0, 2) = 1986;
  write_image(dir + "/g16.png", g16);
  EXPECT_EQ(decode_image_file(dir + "/g16.png").pixels, (std::vector<uint8_t>{7, 7, 7, 255, 255, 255, 255, 255, 255}));
}

TEST(FrameSourceDecode, ExifOrientationIsApplied) {
  // The golden JPEG is stored 640x480 with orientation 6 (rotate 90 degrees clockwise).
  const auto img = decode_image_file(testing::golden_path("preprocess/jpeg_exif_rot90.jpg"));
  EXPECT_EQ(img.width, 480);
  EXPECT_EQ(img.height, 640);
}

TEST(FrameSourceDecode, CompleteJpegsAreAccepted) {
  const std::string dir = testing::temp_dir("decode");
  write_image(dir + "/a.jpg", tagged_image(32, 16, 9));
  EXPECT_EQ(decode_image_file(dir + "/a.jpg").width, 32);
  // Data after the end-of-image marker (camera trailers, motion photos) is fine.
  write_bytes(dir + "/trailer.jpg", read_bytes(dir + "/a.jpg") + std::string("TRAILER\xFF\x00 junk", 14));
  EXPECT_EQ(decode_image_file(dir + "/trailer.jpg").width, 32);
}

TEST(FrameSourceDecode, BadFilesGiveOneLineErrorsNamingTheFile) {
  const std::string dir = testing::temp_dir("decode");
  write_image(dir + "/ok.png", tagged_image(64, 48, 1));
  write_image(dir + "/ok.jpg", tagged_image(64, 48, 1));
  const std::string png = read_bytes(dir + "/ok.png");
  const std::string jpg = read_bytes(dir + "/ok.jpg");
  write_bytes(dir + "/truncated.png", png.substr(0, png.size() / 2));
  write_bytes(dir + "/truncated.jpg", jpg.substr(0, jpg.size() * 2 / 3));
  write_bytes(dir + "/garbage.png", "this is not an image at all");
  write_bytes(dir + "/empty.png", "");
  for (const char* name : {"truncated.png", "truncated.jpg", "garbage.png", "empty.png", "missing.png"}) {
    SCOPED_TRACE(name);
    const std::string path = dir + "/" + name;
    const std::string msg = error_of([&] { decode_image_file(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  EXPECT_NE(error_of([&] { decode_image_file(dir); }).find("directory"), std::string::npos);
  EXPECT_NE(error_of([&] { decode_image_file(dir + "/truncated.jpg"); }).find("truncated"), std::string::npos);
}

TEST(FrameSourceDecode, UnsupportedMatsAreRejected) {
  EXPECT_THROW(rgb_from_mat(cv::Mat(), "x"), ImageDecodeError);
  EXPECT_THROW(rgb_from_mat(cv::Mat(2, 2, CV_32FC3), "x"), ImageDecodeError);
  EXPECT_THROW(rgb_from_mat(cv::Mat(2, 2, CV_8UC2), "x"), ImageDecodeError);
}

}  // namespace
}  // namespace longstream::cli
