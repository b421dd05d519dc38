// Calibration files (untrusted input): each accepted format gives the values it holds,
// in the OpenCV pixel convention; malformed or non-pinhole content is one clear error.
#include <gtest/gtest.h>

#include "engine/pose/calibration_file.hpp"

namespace {

using namespace longstream::pose;

void expect_k(const Calibration& c, float fx, float fy, float cx, float cy) {
  EXPECT_FLOAT_EQ(c.K.fx, fx);
  EXPECT_FLOAT_EQ(c.K.fy, fy);
  EXPECT_FLOAT_EQ(c.K.cx, cx);
  EXPECT_FLOAT_EQ(c.K.cy, cy);
}

std::string error_of(const std::string& text) {
  try {
    parse_calibration(text);
  } catch (const CalibrationError& e) {
    return e.what();
  }
  return "(accepted)";
}

// As cv::FileStorage writes it (OpenCV's calibration sample), multi-line data included.
const char kOpenCvYaml[] = R"(%YAML:1.0
---
calibration_time: "Mon 01 Jan 2024"
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.2e+02, 0., 3.195e+02, 0., 5.21e+02,
       2.395e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0., 0., 0., 0., 0. ]
avg_reprojection_error: 0.25
)";

TEST(CalibrationFile, OpenCvYaml) {
  const auto c = parse_calibration(kOpenCvYaml);
  EXPECT_EQ(c.format, "opencv-yaml");
  expect_k(c, 520, 521, 319.5f, 239.5f);
  EXPECT_EQ(c.width, 640);
  EXPECT_EQ(c.height, 480);
  EXPECT_FALSE(c.distorted);
  std::string distorted = kOpenCvYaml;
  distorted.replace(distorted.find("[ 0., 0., 0."), 12, "[ 0.1, 0., 0.");
  EXPECT_TRUE(parse_calibration(distorted).distorted);
}

// ROS camera_calibration's camera_info YAML: plain mappings, no !!opencv-matrix tag.
TEST(CalibrationFile, RosCameraInfoYaml) {
  const auto c = parse_calibration(R"(image_width: 1242
image_height: 375
camera_name: kitti_02
camera_matrix:
  rows: 3
  cols: 3
  data: [721.5377, 0, 609.5593, 0, 721.5377, 172.854, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [0, 0, 0, 0, 0]
projection_matrix:
  rows: 3
  cols: 4
  data: [721.5377, 0, 609.5593, 44.85728, 0, 721.5377, 172.854, 0.2163791, 0, 0, 1, 0.002745884]
)");
  EXPECT_EQ(c.format, "opencv-yaml");
  expect_k(c, 721.5377f, 721.5377f, 609.5593f, 172.854f);
  EXPECT_EQ(c.width, 1242);
  EXPECT_FALSE(c.distorted);
}

TEST(CalibrationFile, OpenCvJsonShapes) {
  expect_k(parse_calibration(R"({"camera_matrix": [[500, 0, 320], [0, 510, 240], [0, 0, 1]]})"), 500, 510, 320, 240);
  expect_k(parse_calibration(R"({"K": [500, 0, 320, 0, 510, 240, 0, 0, 1], "image_width": 641, "image_height": 481})"),
           500, 510, 320, 240);
  const auto fs = parse_calibration(R"({"cameraMatrix": {"type_id": "opencv-matrix", "rows": 3, "cols": 3, "dt": "d",
      "data": [400.5, 0, 300, 0, 400.5, 200, 0, 0, 1]}, "distCoeffs": [[0.01, 0, 0, 0, 0]]})");
  EXPECT_EQ(fs.format, "opencv-json");
  expect_k(fs, 400.5f, 400.5f, 300, 200);
  EXPECT_TRUE(fs.distorted);
}

TEST(CalibrationFile, KittiP2AndRawCamToCam) {
  const auto c = parse_calibration(
      "P0: 7.188560e+02 0.000000e+00 6.071928e+02 0.000000e+00 0.000000e+00 7.188560e+02 1.852157e+02 "
      "0.000000e+00 0.000000e+00 0.000000e+00 1.000000e+00 0.000000e+00\n"
      "P2: 7.188560e+02 0.000000e+00 6.071928e+02 4.538225e+01 0.000000e+00 7.188560e+02 1.852157e+02 "
      "-1.130887e-01 0.000000e+00 0.000000e+00 1.000000e+00 3.779761e-03\n"
      "Tr: 4.276802e-04 -9.999672e-01 -8.084491e-03 -1.198459e-02 -7.210626e-03 8.081198e-03 -9.999413e-01 "
      "-5.403984e-02 9.999738e-01 4.859485e-04 -7.206933e-03 -2.921968e-01\n");
  EXPECT_EQ(c.format, "kitti");
  expect_k(c, 718.856f, 718.856f, 607.1928f, 185.2157f);
  EXPECT_EQ(c.width, 0);
  const auto raw = parse_calibration(
      "calib_time: 09-Jan-2012 13:57:47\nS_rect_02: 1.242000e+03 3.750000e+02\n"
      "P_rect_02: 7.215377e+02 0.000000e+00 6.095593e+02 4.485728e+01 0.000000e+00 7.215377e+02 1.728540e+02 "
      "2.163791e-01 0.000000e+00 0.000000e+00 1.000000e+00 2.745884e-03\n");
  expect_k(raw, 721.5377f, 721.5377f, 609.5593f, 172.854f);
  EXPECT_EQ(raw.width, 1242);
  EXPECT_EQ(raw.height, 375);
}

TEST(CalibrationFile, ColmapCamerasTxtShiftsThePrincipalPoint) {
  const auto c = parse_calibration(
      "# Camera list with one line of data per camera:\n#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
      "1 PINHOLE 640 480 500 510 320 240\n");
  EXPECT_EQ(c.format, "colmap");
  expect_k(c, 500, 510, 319.5f, 239.5f);  // COLMAP's (320, 240) is OpenCV's (319.5, 239.5)
  EXPECT_EQ(c.width, 640);
  const auto s = parse_calibration("3 SIMPLE_RADIAL 800 600 700 400 300 0.02\n");
  expect_k(s, 700, 700, 399.5f, 299.5f);
  EXPECT_TRUE(s.distorted);
  EXPECT_FALSE(parse_calibration("1 OPENCV 800 600 700 701 400 300 0 0 0 0").distorted);
}

TEST(CalibrationFile, IntrinsicsList) {
  expect_k(parse_intrinsics_list("718.856,718.856,607.1928,185.2157"), 718.856f, 718.856f, 607.1928f, 185.2157f);
  for (const char* bad : {"", "1,2,3", "1,2,3,4,5", "1,,3,4", "a,2,3,4", "1,2,3,nan", "1,2,3,inf", "1 2 3 4"})
    EXPECT_THROW(parse_intrinsics_list(bad), CalibrationError) << bad;
}

TEST(CalibrationFile, MalformedInputIsOneNamedError) {
  EXPECT_NE(error_of("").find("empty"), std::string::npos);
  EXPECT_NE(error_of("{").find("JSON"), std::string::npos);
  EXPECT_NE(error_of("[1, 2]").find("CAMERA_ID"), std::string::npos);  // not a JSON object: read as cameras.txt
  EXPECT_NE(error_of(R"({"camera_matrix": [[500, 0, 320], [0, 510, 240]]})").find("3 rows"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera_matrix": [[500, 2, 320], [0, 510, 240], [0, 0, 1]]})").find("skew"), std::string::npos);
  EXPECT_NE(error_of(R"({"camera_matrix": [[500, 0, 320], [0, 510, 240], [0, 0, 2]]})").find("not a camera matrix"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"K": [1,0,0,0,1,0,0,0,1], "camera_matrix": [1,0,0,0,1,0,0,0,1]})").find("both"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"K": [1,0,0,0,1,0,0,0,1], "image_width": 640})").find("both image_width"), std::string::npos);
  EXPECT_NE(error_of(R"({"K": [1,0,0,0,1,0,0,0,1], "image_width": 64.5, "image_height": 2})").find("whole number"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"K": {"rows": 3, "cols": 4, "data": [1,0,0,0,1,0,0,0,1]}})").find("rows x cols"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"K": {"rows": 99999999999, "cols": 99999999999, "data": []}})").find("1..64"),
            std::string::npos);
  std::string yaml = kOpenCvYaml;
  EXPECT_NE(error_of(yaml.substr(0, yaml.find(" 0., 0., 1. ]"))).find("closing"), std::string::npos);
  std::string rows2 = kOpenCvYaml;
  rows2.replace(rows2.find("rows: 3"), 7, "rows: 2");
  EXPECT_NE(error_of(rows2).find("rows 3"), std::string::npos);
  std::string word = kOpenCvYaml;
  word.replace(word.find("5.2e+02"), 7, "fivehun");
  EXPECT_NE(error_of(word).find("not a finite number"), std::string::npos);
  EXPECT_NE(error_of("%YAML:1.0\nfoo: 1\n").find("no camera_matrix"), std::string::npos);
  EXPECT_NE(error_of("camera_matrix:\n  rows: 3\n  cols: 3\n").find("has no data"), std::string::npos);
  EXPECT_NE(error_of("P2: 1 0 2 0 0 1 2 0 0 0 1\n").find("12 values"), std::string::npos);
  EXPECT_NE(error_of("P2: 1 0 2 0 0 1 2 0 0 0 1 0\nP2: 1 0 2 0 0 1 2 0 0 0 1 0\n").find("second"), std::string::npos);
  EXPECT_NE(error_of("1 PINHOLE 640 480 500 510 320\n").find("4 parameters"), std::string::npos);
  EXPECT_NE(error_of("1 FISHEYE 640 480 500 510 320 2\n").find("not supported"), std::string::npos);
  EXPECT_NE(error_of("1 PINHOLE 0 480 500 510 320 240\n").find("WIDTH"), std::string::npos);
  EXPECT_NE(error_of("1 PINHOLE 640 480 500 510 320 240\n2 PINHOLE 640 480 500 510 320 240\n").find("exactly one"),
            std::string::npos);
  EXPECT_NE(error_of("# only comments\n").find("no camera line"), std::string::npos);
}

}  // namespace
