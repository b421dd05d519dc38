// cli/image_decode: the Pillow-compatible conversions and the errors for bad files.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "io/sources/image_decode.hpp"
#include "tests/cli/frame_source_test_files.hpp"
#include "tests/support/golden.hpp"

namespace longstream::cli {
namespace {

using namespace test_files;

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const io::ImageDecodeError& e) {
    return e.what();
  }
  return "";
}

TEST(FrameSourceDecode, ColourPngIsRgbOrdered) {
  const std::string dir = testing::temp_dir("decode");
  write_image(dir + "/a.png", tagged_image(5, 3, 77));
  const auto img = io::decode_image_file(dir + "/a.png");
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
  const auto g = io::decode_image_file(dir + "/g.png");
  for (int i = 0; i < 6; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(g.pixels[3 * i + c], 40 * i);

  // Transparent pixels keep their colour: Pillow's convert("RGB") does not composite.
  cv::Mat bgra(1, 2, CV_8UC4);
  bgra.at<cv::Vec4b>(0, 0) = {10, 20, 30, 0};
  bgra.at<cv::Vec4b>(0, 1) = {200, 100, 50, 128};
  write_image(dir + "/a.png", bgra);
  const auto a = io::decode_image_file(dir + "/a.png");
  EXPECT_EQ(a.pixels, (std::vector<uint8_t>{30, 20, 10, 50, 100, 200}));
}

TEST(FrameSourceDecode, SixteenBitFollowsPillow) {
  const std::string dir = testing::temp_dir("decode");
  // Colour: Pillow keeps the high byte.
  cv::Mat rgb16(1, 1, CV_16UC3);
  rgb16.at<cv::Vec3w>(0, 0) = {0x1234, 0xABCD, 0x00FF};  // B, G, R
  write_image(dir + "/c16.png", rgb16);
  EXPECT_EQ(io::decode_image_file(dir + "/c16.png").pixels, (std::vector<uint8_t>{0x00, 0xAB, 0x12}));
  // Grey: Pillow opens mode I and clamps to 0..255 on convert("RGB").
  cv::Mat g16(1, 3, CV_16UC1);
  g16.at<uint16_t>(0, 0) = 7;
  g16.at<uint16_t>(0, 1) = 255;
  g16.at<uint16_t>(0, 2) = 1986;
  write_image(dir + "/g16.png", g16);
  EXPECT_EQ(io::decode_image_file(dir + "/g16.png").pixels, (std::vector<uint8_t>{7, 7, 7, 255, 255, 255, 255, 255, 255}));
}

// Tiny PNGs written by Pillow 9.4.0, with the RGB bytes Pillow's
// exif_transpose(open(f)).convert("RGB") gives for them.
struct PillowPng {
  const char* name;
  std::string bytes;
  int width, height;
  std::vector<uint8_t> rgb;
};

std::vector<PillowPng> pillow_pngs() {
  using S = std::string;
  return {
      // 3x2 RGB, R = 10..60 row-major, eXIf orientation 6: 2x3 after rotation.
      {"exif6.png",
       S("\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x03\x00\x00\x00\x02\x08\x02"
         "\x00\x00\x00\x12\x16\xf1\x4d\x00\x00\x00\x1a\x65\x58\x49\x66\x4d\x4d\x00\x2a\x00\x00\x00\x08\x00\x01\x01"
         "\x12\x00\x03\x00\x00\x00\x01\x00\x06\x00\x00\x00\x00\x00\x00\xd6\x67\x4b\x69\x00\x00\x00\x11\x49\x44\x41"
         "\x54\x78\x9c\x63\xe4\x62\x60\x80\x20\x16\x39\x18\x0b\x00\x03\x98\x00\x56\xcd\xfb\x49\x24\x00\x00\x00\x00"
         "\x49\x45\x4e\x44\xae\x42\x60\x82", 112),
       2, 3, {40, 0, 0, 10, 0, 0, 50, 0, 0, 20, 0, 0, 60, 0, 0, 30, 0, 0}},
      // 3x2 2-bit palette with a transparent entry 0 (alpha dropped, colour kept).
      {"palette.png",
       S("\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x03\x00\x00\x00\x02\x02\x03"
         "\x00\x00\x00\xe0\x1a\x8e\x89\x00\x00\x00\x0c\x50\x4c\x54\x45\x00\x00\x00\xc8\x64\x32\x07\x08\x09\x00\x00"
         "\x00\x0d\xd6\xb8\x0f\x00\x00\x00\x01\x74\x52\x4e\x53\x00\x40\xe6\xd8\x66\x00\x00\x00\x0c\x49\x44\x41\x54"
         "\x78\x9c\x63\xf0\x60\x98\x00\x00\x01\x6c\x00\xd9\x1d\x63\xa9\xce\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42"
         "\x60\x82", 106),
       3, 2, {200, 100, 50, 0, 0, 0, 7, 8, 9, 7, 8, 9, 200, 100, 50, 0, 0, 0}},
      // 3x2 1-bit (mode "1"): 0/255.
      {"bw.png",
       S("\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x03\x00\x00\x00\x02\x01\x00"
         "\x00\x00\x00\xb5\x0f\x5b\xb7\x00\x00\x00\x0c\x49\x44\x41\x54\x78\x9c\x63\x58\xc0\xa0\x00\x00\x02\x04\x00"
         "\xc1\x34\xc3\x28\xa3\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82", 69),
       3, 2, {255, 255, 255, 0, 0, 0, 255, 255, 255, 0, 0, 0, 0, 0, 0, 255, 255, 255}},
  };
}

TEST(FrameSourceDecode, PillowWrittenPngsDecodeAsPillowDoes) {
  const std::string dir = testing::temp_dir("decode");
  for (const auto& png : pillow_pngs()) {
    SCOPED_TRACE(png.name);
    write_bytes(dir + "/" + png.name, png.bytes);
    const auto img = io::decode_image_file(dir + "/" + png.name);
    EXPECT_EQ(img.width, png.width);
    EXPECT_EQ(img.height, png.height);
    EXPECT_EQ(img.pixels, png.rgb);
  }
}

TEST(FrameSourceDecode, ExifOrientationIsApplied) {
  // The golden JPEG is stored 640x480 with orientation 6 (rotate 90 degrees clockwise).
  const auto img = io::decode_image_file(testing::golden_path("preprocess/jpeg_exif_rot90.jpg"));
  EXPECT_EQ(img.width, 480);
  EXPECT_EQ(img.height, 640);
}

TEST(FrameSourceDecode, CompleteJpegsAreAccepted) {
  const std::string dir = testing::temp_dir("decode");
  write_image(dir + "/a.jpg", tagged_image(32, 16, 9));
  EXPECT_EQ(io::decode_image_file(dir + "/a.jpg").width, 32);
  // Data after the end-of-image marker (camera trailers, motion photos) is fine.
  write_bytes(dir + "/trailer.jpg", read_bytes(dir + "/a.jpg") + std::string("TRAILER\xFF\x00 junk", 14));
  EXPECT_EQ(io::decode_image_file(dir + "/trailer.jpg").width, 32);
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
    const std::string msg = error_of([&] { io::decode_image_file(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  EXPECT_NE(error_of([&] { io::decode_image_file(dir); }).find("directory"), std::string::npos);
  EXPECT_NE(error_of([&] { io::decode_image_file(dir + "/truncated.jpg"); }).find("truncated"), std::string::npos);
}

TEST(FrameSourceDecode, UnsupportedMatsAreRejected) {
  EXPECT_THROW(io::rgb_from_mat(cv::Mat(), "x"), io::ImageDecodeError);
  EXPECT_THROW(io::rgb_from_mat(cv::Mat(2, 2, CV_32FC3), "x"), io::ImageDecodeError);
  EXPECT_THROW(io::rgb_from_mat(cv::Mat(2, 2, CV_8UC2), "x"), io::ImageDecodeError);
}

}  // namespace
}  // namespace longstream::cli
