// SequenceWriter end to end on the golden stream_causal outputs: every file exists and
// parses back to the values that went in (npy header/shape/values, PLY header/count/
// records, pose text values), plus the writer's refusal and overwrite rules.
#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "io/writers/image_files.hpp"
#include "engine/preprocess/model_input_rgb8.hpp"
#include "io/formats/merged_point_cloud.hpp"
#include "engine/random/numpy_generator.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "io/writers/sequence_writer.hpp"
#include "engine/pose/pose_chain.hpp"
#include "engine/pose/unproject.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/golden.hpp"
#include "tests/cli/golden_frame_results.hpp"

namespace {

namespace fs = std::filesystem;
using namespace longstream;
using longstream::testing::golden_file;

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::vector<double>> read_rows(const std::string& path, std::string* header) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '#') {
      if (header) *header = line;
      continue;
    }
    std::vector<double> row;
    const char* p = line.data();
    const char* end = p + line.size();
    while (p < end) {
      while (p < end && *p == ' ') ++p;
      if (p >= end) break;
      double v;
      auto r = std::from_chars(p, end, v);
      EXPECT_EQ(r.ec, std::errc()) << path << ": " << line;
      if (r.ec != std::errc()) break;
      row.push_back(v);
      p = r.ptr;
    }
    rows.push_back(row);
  }
  return rows;
}

class OutputsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    frames_ = new std::vector<io::FrameResult>(longstream::testing::golden_frame_results());
    dir_ = new std::string(longstream::testing::temp_dir("outputs_seq") + "/seq");
    io::SequenceWriter w;
    w.open(*dir_, io::OutputOptions{});
    for (const auto& f : *frames_) w.add_frame(f);
    w.finish({{"device", "test"}, {"fps", 12.5}});
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete dir_;
  }
  static std::string path(const std::string& rel) { return *dir_ + "/" + rel; }
  static std::vector<io::FrameResult>* frames_;
  static std::string* dir_;
};
std::vector<io::FrameResult>* OutputsTest::frames_ = nullptr;
std::string* OutputsTest::dir_ = nullptr;

TEST_F(OutputsTest, AbsPoseFileHoldsTheFloat32ExtrinsicsExactly) {
  std::string header;
  const auto rows = read_rows(path("poses/abs_pose.txt"), &header);
  EXPECT_EQ(header, "# w2c");
  ASSERT_EQ(rows.size(), 20u);
  const auto ref = golden_file("tiny_io.safetensors").to_f32("stream_causal/extrinsics_w2c");
  std::vector<float> got;
  for (size_t s = 0; s < rows.size(); ++s) {
    ASSERT_EQ(rows[s].size(), 13u);
    EXPECT_EQ(rows[s][0], double(s));
    const auto e = (*frames_)[s].w2c.as_3x4();
    const int order[12] = {0, 1, 2, 4, 5, 6, 8, 9, 10, 3, 7, 11};  // R row-major, then t
    for (int k = 0; k < 12; ++k) {
      EXPECT_EQ(rows[s][1 + k], double(e[order[k]])) << "frame " << s << " value " << k;  // repr round-trips
      got.push_back(float(rows[s][1 + k]));
    }
  }
  // And against the golden extrinsics, in the file's order.
  std::vector<float> ref_file;
  for (size_t s = 0; s < 20; ++s) {
    const int order[12] = {0, 1, 2, 4, 5, 6, 8, 9, 10, 3, 7, 11};
    for (int k = 0; k < 12; ++k) ref_file.push_back(ref[12 * s + order[k]]);
  }
  EXPECT_TENSOR_NEAR(std::span<const float>(got), std::span<const float>(ref_file), 3e-5, 3e-5, "abs_pose.txt");
}

TEST_F(OutputsTest, IntriAndRelPoseFiles) {
  std::string header;
  const auto intri = read_rows(path("poses/intri.txt"), &header);
  EXPECT_EQ(header, "# fx fy cx cy");
  ASSERT_EQ(intri.size(), 20u);
  const auto kref = golden_file("tiny_io.safetensors").to_f32("stream_causal/intrinsics");
  for (size_t s = 0; s < 20; ++s) {
    ASSERT_EQ(intri[s].size(), 5u);
    EXPECT_NEAR(intri[s][1], kref[9 * s + 0], 3e-5 * 120);
    EXPECT_NEAR(intri[s][2], kref[9 * s + 4], 3e-5 * 120);
    EXPECT_EQ(intri[s][3], 35.0);
    EXPECT_EQ(intri[s][4], 28.0);
  }
  const auto rel = read_rows(path("poses/rel_pose.txt"), &header);
  EXPECT_EQ(header, "# tx ty tz qx qy qz qw fov_h fov_w");
  ASSERT_EQ(rel.size(), 20u);
  for (size_t s = 0; s < 20; ++s)
    for (int k = 0; k < 9; ++k) EXPECT_EQ(rel[s][1 + k], double((*frames_)[s].rel_pose_enc[k]));
  // Lines look like the official str(float) output.
  const std::string text = read_text(path("poses/intri.txt"));
  EXPECT_NE(text.find(" 35.0 28.0\n"), std::string::npos);
}

TEST_F(OutputsTest, TumAndKittiTrajectoriesAreCameraToWorld) {
  const auto tum = read_rows(path("poses/trajectory_tum.txt"), nullptr);
  const auto kitti = read_rows(path("poses/trajectory_kitti.txt"), nullptr);
  ASSERT_EQ(tum.size(), 20u);
  ASSERT_EQ(kitti.size(), 20u);
  for (size_t s = 0; s < 20; ++s) {
    const auto centre = pose::camera_center((*frames_)[s].w2c);
    ASSERT_EQ(tum[s].size(), 8u);
    ASSERT_EQ(kitti[s].size(), 12u);
    EXPECT_EQ(tum[s][0], double(s));
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(tum[s][1 + k], centre[k]);  // -R^T t in float64, printed round-trip
      EXPECT_EQ(kitti[s][4 * k + 3], tum[s][1 + k]);
    }
    const double qn = std::sqrt(tum[s][4] * tum[s][4] + tum[s][5] * tum[s][5] + tum[s][6] * tum[s][6] + tum[s][7] * tum[s][7]);
    EXPECT_NEAR(qn, 1.0, 1e-6);
    EXPECT_GE(tum[s][7], 0.0);
    // KITTI rotation = R_w2c^T.
    const auto& R = (*frames_)[s].w2c.R;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(kitti[s][4 * r + c], double(R[3 * c + r]));
  }
}

TEST_F(OutputsTest, DepthNpyHeaderShapeAndValues) {
  for (int s : {0, 7, 19}) {
    char name[64];
    std::snprintf(name, sizeof(name), "depth/dpt/frame_%06d.npy", s);
    const std::string raw = read_text(path(name));
    ASSERT_GT(raw.size(), 10u);
    EXPECT_EQ(raw.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
    const size_t hlen = uint8_t(raw[8]) | (size_t(uint8_t(raw[9])) << 8);
    EXPECT_EQ((10 + hlen) % 64, 0u);
    const std::string dict = raw.substr(10, hlen);
    EXPECT_NE(dict.find("'descr': '<f4'"), std::string::npos) << dict;
    EXPECT_NE(dict.find("'fortran_order': False"), std::string::npos);
    EXPECT_NE(dict.find("'shape': (56, 70)"), std::string::npos);
    EXPECT_EQ(dict.back(), '\n');
    EXPECT_EQ(raw.size(), 10 + hlen + 56 * 70 * 4);
    const auto a = io::read_npy(path(name));
    EXPECT_EQ(a.shape, (std::vector<int64_t>{56, 70}));
    const auto& d = (*frames_)[s].depth;
    ASSERT_EQ(a.values.size(), d.size());
    for (size_t i = 0; i < d.size(); ++i) ASSERT_EQ(a.values[i], double(d[i]));
  }
}

TEST_F(OutputsTest, FramePlyFilesHaveTheOfficialLayout) {
  const std::string file = path("points/point_head/frame_000003.ply");
  const std::string raw = read_text(file);
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3920\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  ASSERT_EQ(raw.substr(0, header.size()), header);
  EXPECT_EQ(raw.size(), header.size() + 3920 * 15);
  const auto& f = (*frames_)[3];
  const auto world = pose::camera_points_to_world(f.points_cam, f.w2c);
  // Record 17 by hand: 3 x f32 then 3 x u8.
  float xyz[3];
  std::memcpy(xyz, raw.data() + header.size() + 17 * 15, 12);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(xyz[k], world[3 * 17 + k]);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(uint8_t(raw[header.size() + 17 * 15 + 12 + k]), f.rgb[3 * 17 + k]);
  const auto cloud = io::read_ply(file);
  EXPECT_EQ(cloud.xyz, world);
  EXPECT_EQ(cloud.rgb, f.rgb);
  const auto dpt = io::read_ply(path("points/dpt_unproj/frame_000003.ply"));
  EXPECT_EQ(dpt.xyz, pose::unproject_depth_to_world(f.depth, 56, 70, f.intrinsics, f.w2c));
}

TEST_F(OutputsTest, MergedCloudsAreTheConcatenation) {
  const auto npy = io::read_npy(path("points/point_head_full.npy"));
  EXPECT_EQ(npy.shape, (std::vector<int64_t>{20 * 3920, 3}));
  const auto ply = io::read_ply(path("points/point_head_full.ply"));
  ASSERT_EQ(ply.size(), size_t(20 * 3920));
  size_t off = 0;
  for (const auto& f : *frames_) {
    const auto world = pose::camera_points_to_world(f.points_cam, f.w2c);
    for (size_t i = 0; i < world.size(); ++i) {
      ASSERT_EQ(npy.values[off + i], double(world[i]));
      ASSERT_EQ(ply.xyz[off + i], world[i]);
    }
    off += world.size();
  }
  EXPECT_EQ(io::read_ply(path("points/dpt_unproj_full.ply")).size(), size_t(20 * 3920));
}

TEST_F(OutputsTest, ImagesPreviewsAndSummary) {
  const auto& f = (*frames_)[5];
  cv::Mat bgr = cv::imread(path("images/rgb/frame_000005.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(bgr.empty());
  ASSERT_EQ(bgr.rows, 56);
  ASSERT_EQ(bgr.cols, 70);
  for (int p = 0; p < 56 * 70; ++p)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(bgr.data[3 * p + (2 - c)], f.rgb[3 * p + c]);
  cv::Mat preview = cv::imread(path("depth/dpt_plasma/frame_000005.png"), cv::IMREAD_COLOR);
  ASSERT_EQ(preview.rows, 56);
  // The nearest pixel is the darkest end of plasma (blue-purple), the farthest yellow.
  const auto& d = f.depth;
  const size_t near = size_t(std::min_element(d.begin(), d.end()) - d.begin());
  const size_t far = size_t(std::max_element(d.begin(), d.end()) - d.begin());
  const uint8_t* pn = preview.data + 3 * near;
  const uint8_t* pf = preview.data + 3 * far;
  EXPECT_GT(pn[0], pn[1]);  // B > G at the low end
  EXPECT_GT(pf[2], 200);    // R high at the top
  EXPECT_GT(pf[1], 200);    // G high at the top (yellow)
  for (int s = 0; s < 20; ++s) {
    char name[64];
    std::snprintf(name, sizeof(name), "frame_%06d", s);
    for (const std::string sub : {"depth/dpt/", "depth/dpt_plasma/", "images/rgb/"})
      EXPECT_TRUE(fs::exists(path(sub + name + (sub == "depth/dpt/" ? ".npy" : ".png")))) << sub << name;
  }
  const auto j = nlohmann::json::parse(read_text(path("summary.json")));
  EXPECT_EQ(j["device"], "test");
  EXPECT_EQ(j["fps"], 12.5);
  EXPECT_EQ(j["outputs"]["frames"], 20);
  EXPECT_EQ(j["outputs"]["point_head_full_points"], 20 * 3920);
}

TEST(Outputs, RefusesANonEmptyFolderUnlessOverwrite) {
  const std::string dir = longstream::testing::temp_dir("outputs_refuse");
  std::ofstream(dir + "/keep_me.txt") << "x";
  {
    io::SequenceWriter w;
    EXPECT_THROW(w.open(dir, {}), std::runtime_error);
  }
  fs::create_directories(dir + "/depth/dpt");
  std::ofstream(dir + "/depth/dpt/frame_999999.npy") << "stale";
  io::OutputOptions o;
  o.overwrite = true;
  io::SequenceWriter w;
  w.open(dir, o);
  EXPECT_FALSE(fs::exists(dir + "/depth/dpt/frame_999999.npy"));
  EXPECT_TRUE(fs::exists(dir + "/keep_me.txt"));
  io::FrameResult bad;
  bad.height = 2;
  bad.width = 2;
  bad.depth = {1, 2, 3};
  EXPECT_THROW(w.add_frame(bad), std::invalid_argument);
  w.finish(nullptr);
  EXPECT_TRUE(fs::exists(dir + "/summary.json"));
}

TEST(Outputs, SkyMaskZeroesDepthAndDropsPoints) {
  const std::string dir = longstream::testing::temp_dir("outputs_sky") + "/seq";
  io::FrameResult f;
  f.height = 2;
  f.width = 3;
  f.intrinsics = {2, 2, 1.5f, 1};
  f.depth = {1, 2, 3, 4, 5, 6};
  f.points_cam = std::vector<float>(18, 1.f);
  f.rgb = std::vector<uint8_t>(18, 100);
  f.sky_mask = {1, 1, 0, 1, 0, 1};
  io::OutputOptions o;
  o.save_depth_previews = false;
  io::SequenceWriter w;
  w.open(dir, o);
  w.add_frame(f);
  w.finish({});
  const auto d = io::read_npy(dir + "/depth/dpt/frame_000000.npy");
  EXPECT_EQ(d.values, (std::vector<double>{1, 2, 0, 4, 0, 6}));
  EXPECT_EQ(io::read_ply(dir + "/points/point_head/frame_000000.ply").size(), 4u);
  EXPECT_EQ(io::read_ply(dir + "/points/dpt_unproj_full.ply").size(), 4u);
}

// The MP4 previews hold every frame at the model-input size.
TEST(Outputs, PreviewVideosHoldEveryFrame) {
  const std::string dir = longstream::testing::temp_dir("outputs_videos") + "/seq";
  io::OutputOptions o;
  io::SequenceWriter w;
  w.open(dir, o);
  for (int64_t i = 0; i < 4; ++i) {
    io::FrameResult f;
    f.index = i;
    f.height = 28;
    f.width = 42;
    f.intrinsics = {20, 20, 21, 14};
    f.depth.assign(28 * 42, 1.0f + float(i));
    f.depth[5] = 3.0f;
    f.rgb.assign(28 * 42 * 3, uint8_t(40 * i));
    w.add_frame(f);
  }
  w.finish({});
  for (const char* video : {"/images/rgb.mp4", "/depth/dpt_plasma.mp4"}) {
    cv::VideoCapture cap(dir + video);
    ASSERT_TRUE(cap.isOpened()) << video;
    int frames = 0;
    for (cv::Mat m; cap.read(m); ++frames) {
      EXPECT_EQ(m.cols, 42) << video;
      EXPECT_EQ(m.rows, 28) << video;
    }
    EXPECT_EQ(frames, 4) << video;
  }
  io::OutputOptions none;
  none.save_videos = false;
  io::SequenceWriter w2;
  w2.open(dir + "_none", none);
  w2.finish({});
  EXPECT_FALSE(fs::exists(dir + "_none/images/rgb.mp4"));
}

// poses/trajectory.png: a top-down plot of the predicted camera centres.
TEST(Outputs, TrajectoryPlotOfThePrediction) {
  const std::string dir = longstream::testing::temp_dir("outputs_trajectory") + "/seq";
  io::OutputOptions o;
  o.save_videos = false;
  io::SequenceWriter w;
  w.open(dir, o);
  for (int64_t i = 0; i < 3; ++i) {
    io::FrameResult f;
    f.index = i;
    f.height = 2;
    f.width = 2;
    f.w2c.t = {0.f, 0.f, -0.5f * float(i)};
    w.add_frame(f);
  }
  w.finish({});
  const cv::Mat plot = cv::imread(dir + "/poses/trajectory.png");
  ASSERT_FALSE(plot.empty());
  EXPECT_EQ(plot.cols, 800);
  EXPECT_EQ(plot.rows, 800);
}

// A per-frame PLY over its budget holds the official reduction of that frame's points:
// default_rng(frame index).choice(m, budget, replace=False), in that order.
TEST(Outputs, PerFramePointsAreReducedAsTheOfficialExport) {
  const std::string base = longstream::testing::temp_dir("outputs_frame_budget");
  io::FrameResult f;
  f.index = 5;
  f.height = 2;
  f.width = 3;
  f.intrinsics = {2, 2, 1.5f, 1};
  f.depth = {1, 2, 3, 4, 5, 6};
  for (int i = 0; i < 18; ++i) f.points_cam.push_back(float(i));
  f.points_conf = {0.5f, 1.5f, 2.5f, 3.5f, 4.5f, 5.5f};
  f.rgb = std::vector<uint8_t>(18, 100);
  auto write = [&](const std::string& dir, size_t budget) {
    io::OutputOptions o;
    o.save_depth_previews = false;
    o.max_frame_points = budget;
    io::SequenceWriter w;
    w.open(dir, o);
    w.add_frame(f);
    w.finish({});
    return io::read_ply(dir + "/points/point_head/frame_000005.ply");
  };
  const auto full = write(base + "/full", 1000), reduced = write(base + "/reduced", 4);
  ASSERT_EQ(full.size(), 6u);
  ASSERT_EQ(reduced.size(), 4u);
  const auto idx = random::NumpyGenerator(5).choice_without_replacement(6, 4);
  for (size_t s = 0; s < 4; ++s)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(reduced.xyz[3 * s + c], full.xyz[3 * size_t(idx[s]) + c]) << s;
  // Beside each PLY, its points' confidences in the PLY's order (the viewer's threshold).
  const auto conf = io::read_npy(base + "/reduced/points/point_head_conf/frame_000005.npy");
  ASSERT_EQ(conf.shape, std::vector<int64_t>{4});
  for (size_t s = 0; s < 4; ++s) EXPECT_EQ(conf.values[s], f.points_conf[size_t(idx[s])]) << s;
  EXPECT_EQ(io::read_npy(base + "/full/points/point_head_conf/frame_000005.npy").values.size(), 6u);
  // No depth confidence given: no file for that branch.
  EXPECT_FALSE(std::filesystem::exists(base + "/full/points/dpt_unproj_conf/frame_000005.npy"));
}

// Above the budget the merged cloud is the official selection: NumPy's
// default_rng(seed).choice(offered, budget, replace=False) of the concatenation, read
// back from the spill file (which is then removed); within it, the concatenation.
TEST(Outputs, MergedCloudBudgetAndConfidence) {
  const std::string dir = longstream::testing::temp_dir("outputs_merged");
  io::MergedPointCloud m(100, 2.0f, 1, dir + "/m.spill");
  std::vector<float> xyz, conf, offered;
  std::vector<uint8_t> rgb;
  for (int i = 0; i < 1000; ++i) {
    xyz.insert(xyz.end(), {float(i), 0, 0});
    rgb.insert(rgb.end(), {uint8_t(i % 251), 7, 9});
    conf.push_back(i % 2 ? 3.f : 1.f);  // even points below the threshold
    if (i % 2) offered.push_back(float(i));
  }
  m.add(std::span(xyz).subspan(0, 1500), std::span(rgb).subspan(0, 1500), std::span(conf).subspan(0, 500), {});
  m.add(std::span(xyz).subspan(1500), std::span(rgb).subspan(1500), std::span(conf).subspan(500), {});
  EXPECT_EQ(m.offered(), 500u);
  EXPECT_TRUE(fs::exists(dir + "/m.spill"));
  m.write(dir + "/m");
  EXPECT_FALSE(fs::exists(dir + "/m.spill"));
  const auto expect = random::NumpyGenerator(1).choice_without_replacement(500, 100);
  const auto ply = io::read_ply(dir + "/m.ply");
  ASSERT_EQ(ply.size(), 100u);
  for (size_t s = 0; s < 100; ++s) {
    const int x = int(offered[size_t(expect[s])]);
    EXPECT_EQ(ply.xyz[3 * s], float(x)) << s;
    EXPECT_EQ(ply.rgb[3 * s], uint8_t(x % 251)) << s;
  }
  EXPECT_EQ(io::read_npy(dir + "/m.npy").values.size(), 300u);

  // Within the budget: the exact concatenation in order, no spill file.
  io::MergedPointCloud all(2000, 0.f, 0, dir + "/all.spill");
  all.add(xyz, {}, {}, {});
  all.write(dir + "/all");
  EXPECT_FALSE(fs::exists(dir + "/all.spill"));
  EXPECT_EQ(io::read_ply(dir + "/all.ply").xyz, xyz);
}

TEST(Outputs, ExportedRgbTruncatesAndPlyScalesUnitColours) {
  // Planar R = {0, 0.999}, G = {1.5, -1}, B = {0.5, 1} for a 1 x 2 image.
  const std::vector<float> chw{0.f, 0.999f, 1.5f, -1.f, 0.5f, 1.f};
  const auto rgb = preprocess::rgb8_from_model_input(chw, 1, 2);
  EXPECT_EQ(rgb, (std::vector<uint8_t>{0, 255, 127, 254, 0, 255}));
  const std::string dir = longstream::testing::temp_dir("outputs_ply");
  io::write_ply(dir + "/c.ply", std::vector<float>{0, 0, 0, 1, 1, 1}, std::vector<uint8_t>{0, 1, 1, 1, 0, 0});
  EXPECT_EQ(io::read_ply(dir + "/c.ply").rgb, (std::vector<uint8_t>{0, 255, 255, 255, 0, 0}));
  io::write_ply(dir + "/n.ply", std::vector<float>{1, 2, 3}, {});
  const auto n = io::read_ply(dir + "/n.ply");
  EXPECT_EQ(n.xyz, (std::vector<float>{1, 2, 3}));
  EXPECT_TRUE(n.rgb.empty());
  std::ofstream(dir + "/bad.ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n";
  EXPECT_THROW(io::read_ply(dir + "/bad.ply"), std::runtime_error);
  std::ofstream(dir + "/bad.npy") << "hello";
  EXPECT_THROW(io::read_npy(dir + "/bad.npy"), std::runtime_error);
}

}  // namespace
