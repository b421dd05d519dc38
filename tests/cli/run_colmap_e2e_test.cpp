// `longstream run` with known intrinsics (a calibration file), masks in the official
// sky_masks/ naming, a confidence percentile and --colmap, on the tiny golden model:
// the given intrinsics reach the unprojection and the COLMAP cameras, masked pixels
// leave every point output, COLMAP reads the model, and `longstream export` of the run
// folder rebuilds the same model byte for byte (and, in the same call, a .glb of the run's cloud).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "io/formats/camera_frustum.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "io/writers/run_folder.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/pattern_frames.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/glb_reader.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

constexpr int kW0 = 140, kH0 = 112;  // originals; --size 70 gives the tiny model's 70 x 56

void write_originals(const std::string& dir, int n) { write_frames(dir, n, kW0, kH0, 0.1, 0.07); }

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST_F(DeviceTest, RunWithCalibrationMasksAndColmap) {
  const std::string dir = temp_dir("run_colmap");
  write_originals(dir + "/frames", 4);
  // Masks at the original size, official naming <parent>__<stem>.png: frame 1 loses its
  // left half (x < 70 -> x < 35 at model size); the others keep everything.
  fs::create_directories(dir + "/masks");
  for (int f = 0; f < 4; ++f) {
    cv::Mat m(kH0, kW0, CV_8U, cv::Scalar(255));
    if (f == 1) m(cv::Rect(0, 0, kW0 / 2, kH0)).setTo(0);
    char name[48];
    std::snprintf(name, sizeof name, "/masks/frames__img_%03d.png", f);
    cv::imwrite(dir + name, m);
  }
  std::ofstream(dir + "/calib.yaml") << "%YAML:1.0\n---\nimage_width: 140\nimage_height: 112\n"
                                        "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                                        "   data: [ 100., 0., 69.5, 0., 100., 55.5, 0., 0., 1. ]\n";
  const std::string common = "--model " + golden_path("tiny_weights.safetensors") + " --input " + dir +
                             "/frames --size 70 --mode streaming --keyframe-stride 4 --refresh 3 --no-videos --quiet";
  auto r = run_longstream("run " + common + " --output " + dir + "/out --colmap " + dir + "/col --calibration " + dir +
                              "/calib.yaml --masks " + dir + "/masks --confidence-percentile 10",
                          dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("[vulkan validation]"), std::string::npos) << r.err;  // ctest sets LONGSTREAM_VALIDATION=1

  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["intrinsics"]["used"], "given");
  EXPECT_EQ(summary["intrinsics"]["given"]["format"], "opencv-yaml");
  // (69.5 + 0.5) * 70 / 140 - 0.5 = 34.5; (55.5 + 0.5) * 56 / 112 - 0.5 = 27.5.
  EXPECT_EQ(summary["intrinsics"]["given"]["model"],
            (nlohmann::json{{"fx", 50.0}, {"fy", 50.0}, {"cx", 34.5}, {"cy", 27.5}}));
  EXPECT_EQ(summary["intrinsics"]["focal_error_vs_given"]["frames"], 4);
  EXPECT_EQ(summary["point_filter"]["confidence_percentile"], 10.0);
  EXPECT_EQ(summary["outputs"]["colmap"]["points3D"], summary["outputs"]["dpt_unproj_full_points"]);
  EXPECT_NE(read_text(dir + "/out/poses/intri_known.txt").find("\n1 50.0 50.0 34.5 27.5\n"), std::string::npos);
  EXPECT_NE(read_text(dir + "/out/poses/frames.txt").find("\n2 140 112 frames/img_002.png\n"), std::string::npos);

  // Masked pixels: depth zeroed (as the official sky mask), absent from the points.
  const auto depth = io::read_npy(dir + "/out/depth/dpt/frame_000001.npy");
  for (int y = 0; y < 56; ++y)
    for (int x = 0; x < 70; ++x) ASSERT_EQ(depth.values[size_t(y) * 70 + size_t(x)] == 0, x < 35) << x << "," << y;
  const auto frame1 = io::read_ply(dir + "/out/points/dpt_unproj/frame_000001.ply");
  const size_t unmasked = 56 * 35;
  EXPECT_LE(frame1.size(), unmasked - unmasked / 10 + 1);
  EXPECT_GE(frame1.size(), unmasked - unmasked / 10 - 1);
  const std::string log = dir + "/analyzer.txt";
  ASSERT_EQ(std::system(("QT_QPA_PLATFORM=offscreen colmap model_analyzer --path " + dir + "/col/sparse/0 > " + log +
                         " 2>&1").c_str()),
            0)
      << read_text(log);
  EXPECT_NE(read_text(log).find("Images: 4"), std::string::npos) << read_text(log);
  EXPECT_NE(read_text(log).find("Points: " + summary["outputs"]["colmap"]["points3D"].dump()), std::string::npos)
      << read_text(log);
  // The cameras are the given intrinsics in COLMAP's convention (principal point + 0.5).
  fs::create_directories(dir + "/txt");
  ASSERT_EQ(std::system(("QT_QPA_PLATFORM=offscreen colmap model_converter --input_path " + dir +
                         "/col/sparse/0 --output_path " + dir + "/txt --output_type TXT > " + log + " 2>&1").c_str()),
            0)
      << read_text(log);
  EXPECT_NE(read_text(dir + "/txt/cameras.txt").find("\n1 PINHOLE 70 56 50 50 35 28\n"), std::string::npos)
      << read_text(dir + "/txt/cameras.txt");

  // export of the run folder: the same model, byte for byte (intri_known.txt, depth 0
  // where masked, the percentile over the same candidates).
  // With --glb in the same call: the points of the run's merged dpt_unproj cloud, a
  // frustum per frame (docs/outputs.md, "GLB export").
  r = run_longstream("export " + dir + "/out --colmap " + dir + "/col2 --confidence-percentile 10 --quiet --glb " + dir +
                         "/run.glb --cameras",
                     dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"cameras.bin", "images.bin", "points3D.bin"})
    EXPECT_EQ(bytes_of(dir + "/col2/sparse/0/" + f), bytes_of(dir + "/col/sparse/0/" + f)) << f;
  const auto glb = read_glb(dir + "/run.glb");
  const auto merged = io::read_ply(dir + "/out/points/dpt_unproj_full.ply");
  EXPECT_EQ(glb.xyz, merged.xyz);
  EXPECT_EQ(glb.rgb, merged.rgb);
  EXPECT_EQ(glb.cameras, (std::vector<std::string>{"camera_000000", "camera_000001", "camera_000002", "camera_000003"}));
  // The frustums are drawn with the known intrinsics (intri_known.txt) at the model size:
  // edge 0's far ring is centred on image corner (-0.5, -0.5).
  const io::RunFolder run(dir + "/out");
  ASSERT_TRUE(run.frames()[1].known.has_value());
  EXPECT_EQ(run.frames()[1].known->fx, 50.0f);
  const auto corners = io::frustum_corners(run.frames()[1].w2c, *run.frames()[1].known, 70, 56,
                                            glb.extras["camera_size"].get<double>());
  const auto& v = glb.camera_positions[1];
  for (size_t a = 0; a < 3; ++a)
    EXPECT_NEAR((double(v[9 + a]) + v[12 + a] + v[15 + a]) / 3, corners[1][a], 2e-6 * (1 + std::fabs(corners[1][a])));

  // A frame without a mask stops the run with one line naming it.
  fs::remove(dir + "/masks/frames__img_002.png");
  r = run_longstream("run " + common + " --output " + dir + "/out2 --masks " + dir + "/masks", dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("no mask for frames/img_002.png"), std::string::npos) << r.err;
  r = run_longstream("run " + common + " --output " + dir + "/out3 --colmap " + dir + "/col3 --poses-only", dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--colmap needs the depth head"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace longstream::testing
