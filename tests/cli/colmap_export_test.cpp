// The COLMAP export read by the real COLMAP (Debian's colmap: model_analyzer, and
// model_converter to text), and its cameras, poses and points compared with what the
// engine wrote; `longstream export` on a run folder reproduces the run's export byte for
// byte, and applies known intrinsics, masks and the confidence percentile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "io/formats/colmap_model.hpp"
#include "io/formats/merged_point_cloud.hpp"
#include "io/formats/ply_file.hpp"
#include "io/writers/sequence_writer.hpp"
#include "engine/pose/unproject.hpp"
#include "engine/preprocess/intrinsics_mapping.hpp"
#include "tests/cli/golden_frame_results.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

constexpr int H = 56, W = 70;
constexpr int kMaskedFrame = 3;  // its left 20 columns are masked (sky_mask 0)
constexpr int kKnownFrame = 5;   // has known intrinsics

// ---- COLMAP's text model, parsed independently of the writer ----

struct TxtCamera {
  std::string model;
  int width = 0, height = 0;
  std::vector<double> params;
};
struct TxtImage {
  std::array<double, 4> q{};
  std::array<double, 3> t{};
  int camera = 0;
  std::string name;
  std::vector<std::array<double, 3>> points2D;  // x, y, point3D_id
};
struct TxtPoint {
  std::array<double, 3> xyz{};
  std::array<int, 3> rgb{};
  double error = 0;
  std::vector<std::pair<int, int>> track;
};
struct TxtModel {
  std::map<int, TxtCamera> cameras;
  std::map<int, TxtImage> images;
  std::map<long, TxtPoint> points;
};

std::vector<std::string> data_lines(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);)
    if (l.empty() || l[0] != '#') lines.push_back(l);
  return lines;
}

TxtModel read_txt_model(const std::string& dir) {
  TxtModel m;
  for (const auto& l : data_lines(dir + "/cameras.txt")) {
    std::istringstream s(l);
    int id;
    TxtCamera c;
    s >> id >> c.model >> c.width >> c.height;
    for (double p; s >> p;) c.params.push_back(p);
    m.cameras[id] = c;
  }
  // images.txt: two lines per image; the second may be empty (kept by data_lines? no:
  // an empty line is kept, it does not start with '#').
  std::ifstream in(dir + "/images.txt");
  std::string l;
  while (std::getline(in, l)) {
    if (!l.empty() && l[0] == '#') continue;
    if (l.empty()) continue;
    std::istringstream s(l);
    int id;
    TxtImage im;
    s >> id >> im.q[0] >> im.q[1] >> im.q[2] >> im.q[3] >> im.t[0] >> im.t[1] >> im.t[2] >> im.camera >> im.name;
    std::string pts;
    std::getline(in, pts);
    std::istringstream ps(pts);
    for (std::array<double, 3> p; ps >> p[0] >> p[1] >> p[2];) im.points2D.push_back(p);
    m.images[id] = im;
  }
  for (const auto& line : data_lines(dir + "/points3D.txt")) {
    std::istringstream s(line);
    long id;
    TxtPoint p;
    s >> id >> p.xyz[0] >> p.xyz[1] >> p.xyz[2] >> p.rgb[0] >> p.rgb[1] >> p.rgb[2] >> p.error;
    for (int a, b; s >> a >> b;) p.track.push_back({a, b});
    m.points[id] = p;
  }
  return m;
}

// Runs Debian's colmap headless; output in `log`.
int run_colmap(const std::string& args, const std::string& log) {
  const std::string cmd = "QT_QPA_PLATFORM=offscreen colmap " + args + " > " + log + " 2>&1 < /dev/null";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

bool colmap_installed() { return std::system("command -v colmap > /dev/null 2>&1") == 0; }

std::array<double, 9> quat_to_rotation(const std::array<double, 4>& q) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  return {1 - 2 * (y * y + z * z), 2 * (x * y - z * w),     2 * (x * z + y * w),
          2 * (x * y + z * w),     1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
          2 * (x * z - y * w),     2 * (y * z + x * w),     1 - 2 * (x * x + y * y)};
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ColmapExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::string(temp_dir("colmap_export"));
    frames_ = new std::vector<io::FrameResult>(golden_frame_results());
    for (auto& f : *frames_) {
      f.source_width = 2 * W;  // as if the originals were 140 x 112
      f.source_height = 2 * H;
    }
    auto& masked = (*frames_)[kMaskedFrame];
    masked.sky_mask.assign(size_t(H) * W, 1);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < 20; ++x) masked.sky_mask[size_t(y) * W + size_t(x)] = 0;
    (*frames_)[kKnownFrame].known_intrinsics = pose::Intrinsics{60.f, 61.f, 34.25f, 27.75f};
    io::OutputOptions o;
    o.save_videos = false;
    o.save_frame_points = false;
    o.colmap = io::ColmapExportOptions{};
    o.colmap->dir = colmap_dir();
    io::SequenceWriter w;
    w.open(run_dir(), o);
    for (const auto& f : *frames_) w.add_frame(f);
    w.finish({{"device", "test"}});
  }
  static void TearDownTestSuite() {
    delete frames_;
    delete root_;
  }
  void SetUp() override { ASSERT_TRUE(colmap_installed()) << "colmap is not installed (apt-get install colmap)"; }
  static std::string run_dir() { return *root_ + "/run"; }
  static std::string colmap_dir() { return *root_ + "/colmap"; }
  // colmap model_converter to text, then parsed.
  static TxtModel converted(const std::string& sparse, const std::string& label) {
    const std::string out = *root_ + "/txt_" + label;
    fs::create_directories(out);
    EXPECT_EQ(run_colmap("model_converter --input_path " + sparse + " --output_path " + out + " --output_type TXT",
                         out + "/log.txt"),
              0)
        << read_text(out + "/log.txt");
    return read_txt_model(out);
  }
  static std::string* root_;
  static std::vector<io::FrameResult>* frames_;
};
std::string* ColmapExportTest::root_ = nullptr;
std::vector<io::FrameResult>* ColmapExportTest::frames_ = nullptr;

TEST_F(ColmapExportTest, ColmapReadsTheModelWithTheExpectedCounts) {
  const size_t points = 20 * size_t(H) * W - size_t(H) * 20;  // every pixel but the masked ones
  const std::string log = *root_ + "/analyzer.txt";
  ASSERT_EQ(run_colmap("model_analyzer --path " + colmap_dir() + "/sparse/0", log), 0) << read_text(log);
  const std::string text = read_text(log);
  for (const std::string& line : std::vector<std::string>{"Cameras: 20", "Images: 20", "Registered images: 20",
                                 "Points: " + std::to_string(points), "Observations: " + std::to_string(points),
                                 std::string("Mean track length: 1.000000")})
    EXPECT_NE(text.find(line), std::string::npos) << line << " not in:\n" << text;
  const size_t at = text.find("Mean reprojection error: ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_LT(std::stod(text.substr(at + 25)), 1e-3) << text;
  const auto report = nlohmann::json::parse(read_text(colmap_dir() + "/longstream_export.json"));
  EXPECT_EQ(report["points3D"], points);
  EXPECT_EQ(report["complete"], true);
  const auto summary = nlohmann::json::parse(read_text(run_dir() + "/summary.json"));
  EXPECT_EQ(summary["outputs"]["dpt_unproj_full_points"], points);
  EXPECT_EQ(summary["outputs"]["colmap"]["points3D"], points);
  EXPECT_EQ(summary["intrinsics"]["focal_error_vs_given"]["frames"], 1);
  const auto& f = (*frames_)[kKnownFrame];
  EXPECT_NEAR(summary["intrinsics"]["focal_error_vs_given"]["fx"]["mean_signed"].get<double>(),
              double(f.intrinsics.fx) / 60.0 - 1, 1e-12);
  // The images are the model input, at model resolution.
  for (int i : {0, 19}) {
    char name[64];
    std::snprintf(name, sizeof name, "/images/frame_%06d.png", i);
    const cv::Mat img = cv::imread(colmap_dir() + name);
    ASSERT_EQ(img.cols, W);
    ASSERT_EQ(img.rows, H);
    EXPECT_EQ(img.at<cv::Vec3b>(7, 9)[2], (*frames_)[size_t(i)].rgb[(7 * W + 9) * 3]);  // BGR on disk
  }
}

TEST_F(ColmapExportTest, CamerasPosesAndPointsRoundTripThroughColmap) {
  const TxtModel m = converted(colmap_dir() + "/sparse/0", "bin");
  ASSERT_EQ(m.cameras.size(), 20u);
  ASSERT_EQ(m.images.size(), 20u);
  for (const auto& f : *frames_) {
    const int id = int(f.index) + 1;
    ASSERT_TRUE(m.cameras.count(id) && m.images.count(id)) << id;
    const TxtCamera& c = m.cameras.at(id);
    EXPECT_EQ(c.model, "PINHOLE");
    EXPECT_EQ(c.width, W);
    EXPECT_EQ(c.height, H);
    const auto& K = f.camera_intrinsics();
    ASSERT_EQ(c.params.size(), 4u);
    // COLMAP's principal point is OpenCV's + 0.5 (top-left corner at (0, 0)).
    EXPECT_DOUBLE_EQ(c.params[0], K.fx);
    EXPECT_DOUBLE_EQ(c.params[1], K.fy);
    EXPECT_DOUBLE_EQ(c.params[2], double(K.cx) + 0.5);
    EXPECT_DOUBLE_EQ(c.params[3], double(K.cy) + 0.5);
    const TxtImage& im = m.images.at(id);
    EXPECT_EQ(im.camera, id);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", int(f.index));
    EXPECT_EQ(im.name, name);
    const auto R = quat_to_rotation(im.q);
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(R[size_t(k)], f.w2c.R[size_t(k)], 2e-6) << id << " R" << k;
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(im.t[size_t(k)], f.w2c.t[size_t(k)]) << id;
  }
  // Points: the merged dpt_unproj cloud in order, each the unprojection of its track's
  // pixel, whose point2D is that pixel's centre.
  const auto ply = io::read_ply(run_dir() + "/points/dpt_unproj_full.ply");
  ASSERT_EQ(m.points.size(), ply.size());
  std::map<int, std::vector<float>> world;
  for (const auto& f : *frames_)
    world[int(f.index) + 1] = pose::unproject_depth_to_world(f.depth, H, W, f.camera_intrinsics(), f.w2c);
  size_t masked_seen = 0;
  for (size_t k = 0; k < ply.size(); ++k) {
    const auto it = m.points.find(long(k) + 1);
    ASSERT_NE(it, m.points.end()) << k;
    const TxtPoint& p = it->second;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(p.xyz[size_t(c)], double(ply.xyz[3 * k + size_t(c)])) << k;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(p.rgb[size_t(c)], int(ply.rgb[3 * k + size_t(c)])) << k;
    ASSERT_EQ(p.track.size(), 1u);
    const auto [image, idx] = p.track[0];
    const auto& obs = m.images.at(image).points2D.at(size_t(idx));
    ASSERT_EQ(obs[2], double(k + 1));
    const int u = int(obs[0] - 0.5), v = int(obs[1] - 0.5);
    ASSERT_EQ(obs[0], u + 0.5);
    ASSERT_EQ(obs[1], v + 0.5);
    const size_t px = size_t(v) * W + size_t(u);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(float(p.xyz[size_t(c)]), world[image][3 * px + size_t(c)]) << k;
    if (image == kMaskedFrame + 1 && u < 20) ++masked_seen;
    EXPECT_LT(p.error, 1e-3);
  }
  EXPECT_EQ(masked_seen, 0u);
  EXPECT_EQ(m.images.at(kMaskedFrame + 1).points2D.size(), size_t(H) * (W - 20));
}

TEST_F(ColmapExportTest, TextFormatHasTheSameValuesAsColmapsConversion) {
  io::ColmapExportOptions o;
  o.dir = *root_ + "/colmap_text";
  o.text = true;
  io::ColmapExport e(o);
  for (const auto& f : *frames_) {
    const auto world = pose::unproject_depth_to_world(f.depth, H, W, f.camera_intrinsics(), f.w2c);
    const auto keep = io::select_points({}, {}, f.sky_mask, size_t(H) * W);
    e.add_frame({f.index, H, W, f.w2c, f.camera_intrinsics(), f.rgb, world, keep});
  }
  e.finish();
  const TxtModel ours = read_txt_model(o.dir + "/sparse/0");
  const TxtModel theirs = converted(colmap_dir() + "/sparse/0", "bin2");
  ASSERT_EQ(ours.cameras.size(), theirs.cameras.size());
  for (const auto& [id, c] : ours.cameras) EXPECT_EQ(c.params, theirs.cameras.at(id).params) << id;
  for (const auto& [id, im] : ours.images) {
    // COLMAP re-normalises quaternions as it reads them: equal to rounding.
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(im.q[size_t(k)], theirs.images.at(id).q[size_t(k)], 1e-15) << id;
    EXPECT_EQ(im.t, theirs.images.at(id).t) << id;
    EXPECT_EQ(im.points2D, theirs.images.at(id).points2D) << id;
  }
  ASSERT_EQ(ours.points.size(), theirs.points.size());
  for (const auto& [id, p] : ours.points) {
    ASSERT_EQ(p.xyz, theirs.points.at(id).xyz) << id;
    ASSERT_EQ(p.track, theirs.points.at(id).track) << id;
  }
  // And COLMAP reads the text model too.
  EXPECT_EQ(run_colmap("model_analyzer --path " + o.dir + "/sparse/0", *root_ + "/analyzer_text.txt"), 0);
}

// Over the budget the points are the merged cloud's NumPy selection (seed 1), read back
// from the spill file with their origins: each is still its track pixel's unprojection.
TEST_F(ColmapExportTest, BudgetKeepsTheMergedSelectionAndTheOrigins) {
  io::ColmapExportOptions o;
  o.dir = *root_ + "/colmap_budget";
  o.text = true;
  o.max_points = 1000;
  io::ColmapExport e(o);
  io::MergedPointCloud reference(1000, 0.0f, 1, *root_ + "/reference.spill");
  std::map<int, std::vector<float>> world;
  for (const auto& f : *frames_) {
    world[int(f.index) + 1] = pose::unproject_depth_to_world(f.depth, H, W, f.camera_intrinsics(), f.w2c);
    const auto keep = io::select_points({}, {}, f.sky_mask, size_t(H) * W);
    e.add_frame({f.index, H, W, f.w2c, f.camera_intrinsics(), f.rgb, world[int(f.index) + 1], keep});
    reference.add(world[int(f.index) + 1], f.rgb, {}, keep);
  }
  EXPECT_TRUE(fs::exists(o.dir + "/points3D.spill"));
  e.finish();
  EXPECT_FALSE(fs::exists(o.dir + "/points3D.spill"));
  reference.select();
  const TxtModel m = read_txt_model(o.dir + "/sparse/0");
  ASSERT_EQ(m.points.size(), 1000u);
  for (size_t k = 0; k < 1000; ++k) {
    const TxtPoint& p = m.points.at(long(k) + 1);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(float(p.xyz[size_t(c)]), reference.xyz()[3 * k + size_t(c)]) << k;
    const auto& obs = m.images.at(p.track[0].first).points2D.at(size_t(p.track[0].second));
    const size_t px = size_t(obs[1]) * W + size_t(obs[0]);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(float(p.xyz[size_t(c)]), world[p.track[0].first][3 * px + size_t(c)]) << k;
  }
}

TEST_F(ColmapExportTest, ExportCommandReproducesTheRunsExportByteForByte) {
  const std::string dir = *root_ + "/cmd";
  fs::create_directories(dir);
  const auto r = run_longstream("export " + run_dir() + " --colmap " + dir + "/colmap --quiet", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"})
    EXPECT_EQ(read_bytes(dir + "/colmap/sparse/0/" + f), read_bytes(colmap_dir() + "/sparse/0/" + f)) << f;
  // A second export into it needs --overwrite; a folder that is not an export is refused.
  auto again = run_longstream("export " + run_dir() + " --colmap " + dir + "/colmap", dir);
  EXPECT_NE(again.code, 0);
  EXPECT_NE(again.err.find("--overwrite"), std::string::npos) << again.err;
  fs::create_directories(dir + "/mine");
  std::ofstream(dir + "/mine/keep.txt") << "user data";
  auto foreign = run_longstream("export " + run_dir() + " --colmap " + dir + "/mine --overwrite", dir);
  EXPECT_NE(foreign.code, 0);
  EXPECT_NE(foreign.err.find("holds no earlier export"), std::string::npos) << foreign.err;
  EXPECT_EQ(read_text(dir + "/mine/keep.txt"), "user data");
  EXPECT_EQ(run_longstream("export " + run_dir() + " --colmap " + dir + "/colmap --overwrite --quiet", dir).code, 0);
}

TEST_F(ColmapExportTest, ExportAppliesKnownIntrinsicsMasksAndPercentile) {
  const std::string dir = *root_ + "/filters";
  fs::create_directories(dir + "/masks");
  // Frame 7: a 10 x 8 block at (30, 20) masked, given at the model's size.
  cv::Mat mask(H, W, CV_8U, cv::Scalar(255));
  mask(cv::Rect(30, 20, 10, 8)).setTo(0);
  for (int i = 0; i < 20; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/masks/frame_%06d.png", i);
    cv::imwrite(dir + name, i == 7 ? mask : cv::Mat(H, W, CV_8U, cv::Scalar(1)));
  }
  // 100, 100, 69.5, 55.5 in the 140 x 112 originals -> 50, 50, 34.5, 27.5 at 70 x 56.
  const auto r = run_longstream("export " + run_dir() + " --colmap " + dir + "/colmap --colmap-text --shared-camera "
                                "--intrinsics 100,100,69.5,55.5 --masks " + dir + "/masks --confidence-percentile 50 --quiet",
                                dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const TxtModel m = converted(dir + "/colmap/sparse/0", "filters");
  ASSERT_EQ(m.cameras.size(), 1u);
  EXPECT_EQ(m.cameras.at(1).params, (std::vector<double>{50, 50, 35, 28}));
  // Per frame: the candidates (unmasked) with confidence >= their median, by a sort.
  size_t expected = 0;
  for (const auto& f : *frames_) {
    std::vector<float> c;
    for (int p = 0; p < H * W; ++p) {
      const bool sky = !f.sky_mask.empty() && f.sky_mask[size_t(p)] == 0;
      const bool block = f.index == 7 && p / W >= 20 && p / W < 28 && p % W >= 30 && p % W < 40;
      if (!sky && !block) c.push_back(f.depth_conf[size_t(p)]);
    }
    std::vector<float> s = c;
    std::sort(s.begin(), s.end());
    const double median = s.size() % 2 ? s[s.size() / 2] : (double(s[s.size() / 2 - 1]) + s[s.size() / 2]) / 2;
    for (float v : c) expected += double(v) >= median;
    EXPECT_EQ(m.images.at(int(f.index) + 1).camera, 1);
  }
  EXPECT_EQ(m.points.size(), expected);
  for (const auto& p2 : m.images.at(8).points2D) {
    const int u = int(p2[0]), v = int(p2[1]);
    EXPECT_FALSE(u >= 30 && u < 40 && v >= 20 && v < 28) << u << "," << v;
  }
  // The points are unprojected with the given intrinsics.
  const auto& f = (*frames_)[2];
  const auto world = pose::unproject_depth_to_world(f.depth, H, W, {50, 50, 34.5f, 27.5f}, f.w2c);
  const auto& obs = m.images.at(3).points2D.at(0);
  const size_t px = size_t(obs[1]) * W + size_t(obs[0]);
  EXPECT_EQ(float(m.points.at(long(obs[2])).xyz[0]), world[3 * px]);
  const auto report = nlohmann::json::parse(read_text(dir + "/colmap/longstream_export.json"));
  EXPECT_EQ(report["intrinsics"]["used"], "given");
  EXPECT_EQ(report["intrinsics"]["focal_error_vs_given"]["frames"], 20);
}

TEST_F(ColmapExportTest, ExportBadInputIsOneLineAndNonZeroExit) {
  const std::string dir = *root_ + "/bad";
  fs::create_directories(dir + "/empty_masks");
  std::ofstream(dir + "/calib.txt") << "1 PINHOLE 640 480 500 500 320 240\n";
  std::ofstream(dir + "/junk.yaml") << "%YAML:1.0\ncamera_matrix: !!opencv-matrix\n   rows: 3\n";
  struct Case {
    std::string args, message;
  };
  const Case cases[] = {
      {"export " + run_dir() + " --colmap " + dir + "/c1 --masks " + dir + "/empty_masks", "no mask for frame_000000"},
      {"export " + run_dir() + " --colmap " + dir + "/c2 --calibration " + dir + "/calib.txt",
       "is for 640x480 images, but the images are 140x112"},
      {"export " + run_dir() + " --colmap " + dir + "/c3 --calibration " + dir + "/junk.yaml", "junk.yaml"},
      {"export " + run_dir() + " --colmap " + dir + "/c4 --intrinsics 100,100,500,50", "outside the 140x112 image"},
      {"export " + run_dir() + " --colmap " + dir + "/c5 --intrinsics 1,2,3", "fx,fy,cx,cy"},
      {"export " + run_dir() + " --colmap " + dir + "/c6 --confidence-percentile 120", "0..100"},
      {"export " + dir + " --colmap " + dir + "/c7", "not a run output folder"},
      {"export " + run_dir() + " --colmap " + run_dir(), "folder of its own"},
  };
  for (const auto& c : cases) {
    const auto r = run_longstream(c.args, dir);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;  // a line (+ usage)
  }
}

}  // namespace
}  // namespace longstream::testing
