// `longstream export OUT --glb FILE` on run folders written by the run's own writer from
// the 20 golden stream_causal frames: the .glb read back with tinygltf (points, colours,
// positions equal to the run's PLY files, the count select_points chose, one frustum per
// frame, the header and asset), loaded by three.js's GLTFLoader in headless chromium and
// imported by Blender.
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "io/formats/camera_frustum.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "io/formats/point_selection.hpp"
#include "io/writers/sequence_writer.hpp"
#include "engine/pose/camera.hpp"
#include "engine/random/numpy_generator.hpp"
#include "tests/cli/golden_frame_results.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/glb_reader.hpp"
#include "tests/support/headless_chromium.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

constexpr int H = 56, W = 70, kFrames = 20;
constexpr size_t kPixels = size_t(H) * W;
constexpr int kMaskedFrame = 3;  // its left 20 columns are masked (depth 0, no points)

// The parts of the file every export must have right: GLB header, asset, the root
// node's axis change, the points primitive's layout and bounds.
void expect_valid_layout(const std::string& path, const Glb& g) {
  std::ifstream in(path, std::ios::binary);
  uint32_t header[5] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  EXPECT_EQ(header[0], 0x46546C67u);  // "glTF"
  EXPECT_EQ(header[1], 2u);
  EXPECT_EQ(header[2], fs::file_size(path));
  EXPECT_EQ(header[4], 0x4E4F534Au);  // the JSON chunk first
  const auto& m = g.model;
  EXPECT_EQ(m.asset.version, "2.0");
  EXPECT_NE(m.asset.generator.find("longstream"), std::string::npos);
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.defaultScene, 0);
  EXPECT_EQ(m.scenes[0].nodes, std::vector<int>{0});
  EXPECT_EQ(m.nodes[0].name, "world");
  EXPECT_EQ(m.nodes[0].matrix, (std::vector<double>{1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1}));
  EXPECT_EQ(m.extensionsUsed, std::vector<std::string>{"KHR_materials_unlit"});
  ASSERT_EQ(m.materials.size(), 1u);
  EXPECT_TRUE(m.materials[0].extensions.count("KHR_materials_unlit"));
  for (const auto& mesh : m.meshes) {
    const auto& p = mesh.primitives.at(0);
    EXPECT_EQ(p.mode, mesh.name == "points" ? TINYGLTF_MODE_POINTS : TINYGLTF_MODE_TRIANGLES);
    const auto& pos = m.accessors.at(size_t(p.attributes.at("POSITION")));
    const auto& col = m.accessors.at(size_t(p.attributes.at("COLOR_0")));
    EXPECT_EQ(pos.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
    EXPECT_EQ(pos.type, TINYGLTF_TYPE_VEC3);
    EXPECT_EQ(col.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
    EXPECT_EQ(col.type, TINYGLTF_TYPE_VEC4);
    EXPECT_TRUE(col.normalized);
    EXPECT_EQ(col.count, pos.count);
    // Bounds glTF requires, exact.
    const auto v = accessor_values<float>(m, p.attributes.at("POSITION"));
    for (size_t a = 0; a < 3; ++a) {
      float lo = INFINITY, hi = -INFINITY;
      for (size_t i = a; i < v.size(); i += 3) lo = std::min(lo, v[i]), hi = std::max(hi, v[i]);
      EXPECT_EQ(pos.minValues.at(a), double(lo));
      EXPECT_EQ(pos.maxValues.at(a), double(hi));
    }
    for (const auto& view : m.bufferViews) EXPECT_EQ(view.byteOffset % 4, 0u);
  }
}

std::vector<float> frame_conf(const std::string& run, int f) {
  char name[64];
  std::snprintf(name, sizeof name, "/depth/dpt_conf/frame_%06d.npy", f);
  const auto a = io::read_npy(run + name);
  return std::vector<float>(a.values.begin(), a.values.end());
}

io::PlyCloud frame_ply(const std::string& run, const std::string& branch, int f) {
  char name[64];
  std::snprintf(name, sizeof name, "/frame_%06d.ply", f);
  return io::read_ply(run + "/points/" + branch + name);
}

// The pixels with points in the run's per-frame PLY (every pixel, but the masked frame's left 20 columns).
std::vector<uint8_t> unmasked(int f) {
  std::vector<uint8_t> keep(kPixels, 1);
  if (f == kMaskedFrame)
    for (size_t p = 0; p < kPixels; ++p) keep[p] = (p % W) >= 20;
  return keep;
}

class GlbExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { root_ = new std::string(temp_dir("glb_export")); }
  static void TearDownTestSuite() { delete root_; }
  // Each folder is written on first use (ctest runs every test in a process of its own).
  static std::string run_dir() {
    static const std::string dir = write_run("run", true);
    return dir;
  }
  // As `run --frame-files no` writes it (live sources): poses, merged clouds, summary.
  static std::string live_dir() {
    static const std::string dir = write_run("live", false);
    return dir;
  }
  static std::string write_run(const std::string& name, bool frame_files) {
    auto frames = golden_frame_results();
    frames[kMaskedFrame].sky_mask = unmasked(kMaskedFrame);
    io::OutputOptions o;
    o.save_videos = false;
    o.save_depth = o.save_depth_previews = o.save_images = o.save_frame_points = frame_files;
    io::SequenceWriter w;
    w.open(*root_ + "/" + name, o);
    for (const auto& f : frames) w.add_frame(f);
    w.finish({{"device", "test"}, {"settings", {{"model_input", {{"height", H}, {"width", W}}}}}});
    return *root_ + "/" + name;
  }
  // `longstream export RUN --glb <root>/<name> args`; the file's path.
  static std::string glb(const std::string& name) { return *root_ + "/" + name; }
  static CliResult export_glb(const std::string& run, const std::string& name, const std::string& args) {
    return run_longstream("export " + run + " --glb " + glb(name) + " " + args, *root_);
  }
  static std::string* root_;
};
std::string* GlbExportTest::root_ = nullptr;

TEST_F(GlbExportTest, DefaultIsTheMergedDepthCloudWithItsColours) {
  const auto r = export_glb(run_dir(), "default.glb", "");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("wrote " + std::to_string(kFrames * kPixels - 20 * H) + " points and 0 cameras"), std::string::npos)
      << r.err;
  const auto g = read_glb(glb("default.glb"));
  expect_valid_layout(glb("default.glb"), g);
  const auto ply = io::read_ply(run_dir() + "/points/dpt_unproj_full.ply");
  ASSERT_EQ(ply.size(), kFrames * kPixels - 20 * H);  // every pixel but the masked ones
  EXPECT_EQ(g.xyz, ply.xyz);
  EXPECT_EQ(g.rgb, ply.rgb);
  EXPECT_TRUE(g.cameras.empty());
  EXPECT_EQ(g.extras["branch"], "dpt_unproj");
  EXPECT_EQ(g.extras["frames"], "all");
  EXPECT_EQ(g.extras["points"], ply.size());
  EXPECT_EQ(g.extras["source"], "depth maps (depth/dpt/)");
}

TEST_F(GlbExportTest, OneFrameIsThatFramesPly) {
  for (const auto& [branch, frame] : {std::pair<std::string, int>{"point_head", 7}, {"dpt_unproj", kMaskedFrame}}) {
    const std::string name = branch + "_frame.glb";
    const auto r = export_glb(run_dir(), name, "--branch " + branch + " --frame " + std::to_string(frame));
    ASSERT_EQ(r.code, 0) << r.err;
    const auto g = read_glb(glb(name));
    expect_valid_layout(glb(name), g);
    const auto ply = frame_ply(run_dir(), branch, frame);
    EXPECT_EQ(ply.size(), frame == kMaskedFrame ? kPixels - 20 * H : kPixels) << branch;
    EXPECT_EQ(g.xyz, ply.xyz) << branch;
    EXPECT_EQ(g.rgb, ply.rgb) << branch;
    EXPECT_EQ(g.extras["frames"], frame);
  }
}

TEST_F(GlbExportTest, ConfidenceFiltersAndBudgetChooseAsSelectPoints) {
  // The median depth confidence over the sequence: about half the points pass.
  std::vector<float> all;
  for (int f = 0; f < kFrames; ++f) {
    const auto c = frame_conf(run_dir(), f);
    all.insert(all.end(), c.begin(), c.end());
  }
  const float threshold = float(io::linear_percentile(all, 50));
  struct Case {
    std::string args;
    io::PointFilter filter;
  };
  for (const auto& c : {Case{"--min-confidence " + std::to_string(threshold), {float(std::stod(std::to_string(threshold))), 0}},
                        Case{"--confidence-percentile 30", {0, 30}}}) {
    // Expected: the unfiltered PLYs' points (pixel order) that select_points keeps, frame by frame.
    std::vector<float> xyz;
    std::vector<uint8_t> rgb;
    for (int f = 0; f < kFrames; ++f) {
      const auto conf = frame_conf(run_dir(), f);
      const auto keep = unmasked(f);
      const auto selected = io::select_points(c.filter, conf, keep, kPixels);
      const auto ply = frame_ply(run_dir(), "dpt_unproj", f);
      size_t k = 0;  // index among the PLY's points (the unmasked pixels)
      for (size_t p = 0; p < kPixels; ++p) {
        if (!keep[p]) continue;
        if (selected[p]) {
          xyz.insert(xyz.end(), &ply.xyz[3 * k], &ply.xyz[3 * k] + 3);
          rgb.insert(rgb.end(), &ply.rgb[3 * k], &ply.rgb[3 * k] + 3);
        }
        ++k;
      }
      ASSERT_EQ(k, ply.size());
    }
    const auto r = export_glb(run_dir(), "filtered.glb", c.args + " --overwrite");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto g = read_glb(glb("filtered.glb"));
    ASSERT_GT(xyz.size(), 0u);
    ASSERT_LT(xyz.size(), 0.8 * 3 * kFrames * kPixels) << c.args;
    EXPECT_EQ(g.xyz.size(), xyz.size()) << c.args;
    EXPECT_EQ(g.xyz, xyz) << c.args;
    EXPECT_EQ(g.rgb, rgb) << c.args;
  }
  // --max-points: the run's merge rule, NumPy's choice with seed 1 of the merged list.
  const auto r = export_glb(run_dir(), "budget.glb", "--max-points 1000");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto g = read_glb(glb("budget.glb"));
  const auto ply = io::read_ply(run_dir() + "/points/dpt_unproj_full.ply");
  const auto idx = random::NumpyGenerator(1).choice_without_replacement(int64_t(ply.size()), 1000);
  ASSERT_EQ(g.xyz.size(), 3000u);
  for (size_t i = 0; i < idx.size(); ++i)
    for (size_t a = 0; a < 3; ++a) ASSERT_EQ(g.xyz[3 * i + a], ply.xyz[3 * size_t(idx[i]) + a]) << i;
}

TEST_F(GlbExportTest, CamerasAreOneFrustumPerFrameAtTheirPoses) {
  const auto r = export_glb(run_dir(), "cameras.glb", "--branch point_head --cameras");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto g = read_glb(glb("cameras.glb"));
  expect_valid_layout(glb("cameras.glb"), g);
  ASSERT_EQ(g.cameras.size(), size_t(kFrames));
  // The default size: 5 % of the 5th..95th percentile box of the points.
  const auto ply = io::read_ply(run_dir() + "/points/point_head_full.ply");
  EXPECT_EQ(g.xyz, ply.xyz);
  double d2 = 0;
  for (size_t a = 0; a < 3; ++a) {
    std::vector<float> v;
    for (size_t i = a; i < ply.xyz.size(); i += 3) v.push_back(ply.xyz[i]);
    const double lo = io::linear_percentile(v, 5), hi = io::linear_percentile(v, 95);
    d2 += (hi - lo) * (hi - lo);
  }
  const double size = 0.05 * std::sqrt(d2);
  EXPECT_NEAR(g.extras["camera_size"].get<double>(), size, 1e-12 * size);
  const auto frames = golden_frame_results();
  for (int f = 0; f < kFrames; ++f) {
    char name[32];
    std::snprintf(name, sizeof name, "camera_%06d", f);
    EXPECT_EQ(g.cameras[size_t(f)], name);
    const auto& v = g.camera_positions[size_t(f)];
    ASSERT_EQ(v.size(), 3 * io::kFrustumVertices);
    EXPECT_EQ(g.camera_indices[size_t(f)], 3 * io::kFrustumTriangles);
    // Edge 0 starts at the apex (its first 3 vertices ring the camera centre); the
    // rectangle's vertices are at depth `size` in the camera frame.
    const auto& w2c = frames[size_t(f)].w2c;
    const auto c = pose::camera_center(w2c);
    for (size_t a = 0; a < 3; ++a) EXPECT_NEAR((double(v[a]) + v[3 + a] + v[6 + a]) / 3, c[a], 2e-6 * (1 + std::fabs(c[a]))) << f;
    // Edge k runs from the apex to image corner k + 1 (the pixel rectangle through the
    // frame's intrinsics): its far ring of 3 vertices is centred on that corner.
    const auto corners = io::frustum_corners(w2c, frames[size_t(f)].intrinsics, W, H, size);
    for (size_t k = 0; k < 4; ++k)
      for (size_t a = 0; a < 3; ++a) {
        const size_t far = 3 * (6 * k + 3);
        const double mean = (double(v[far + a]) + v[far + 3 + a] + v[far + 6 + a]) / 3;
        EXPECT_NEAR(mean, corners[k + 1][a], 2e-6 * (1 + std::fabs(corners[k + 1][a]))) << f << " corner " << k;
      }
    for (size_t k = 0; k < io::kFrustumVertices; ++k) {
      double z = w2c.t[2];
      for (size_t a = 0; a < 3; ++a) z += double(w2c.R[6 + a]) * v[3 * k + a];
      // Apex-end vertices are at depth ~0 (within the edge radius), the others at `size`.
      const double radius = io::kFrustumEdgeRadius * size * 1.01;
      EXPECT_TRUE(std::fabs(z) <= radius || std::fabs(z - size) <= radius) << f << " vertex " << k << " depth " << z;
    }
  }
  // One frame, a given size: that frame's camera only.
  const auto r2 = export_glb(run_dir(), "one_camera.glb", "--frame 4 --cameras --camera-size 0.5");
  ASSERT_EQ(r2.code, 0) << r2.err;
  const auto g2 = read_glb(glb("one_camera.glb"));
  EXPECT_EQ(g2.cameras, std::vector<std::string>{"camera_000004"});
  EXPECT_EQ(g2.extras["camera_size"], 0.5);
  EXPECT_EQ(g2.xyz, frame_ply(run_dir(), "dpt_unproj", 4).xyz);
}

TEST_F(GlbExportTest, RunWithoutFrameFilesExportsItsMergedClouds) {
  for (const std::string branch : {"dpt_unproj", "point_head"}) {
    const auto r = export_glb(live_dir(), branch + "_live.glb", "--branch " + branch + " --cameras");
    ASSERT_EQ(r.code, 0) << r.err;
    const auto g = read_glb(glb(branch + "_live.glb"));
    expect_valid_layout(glb(branch + "_live.glb"), g);
    const auto ply = io::read_ply(live_dir() + "/points/" + branch + "_full.ply");
    EXPECT_EQ(g.xyz, ply.xyz);
    EXPECT_EQ(g.rgb, ply.rgb);
    EXPECT_EQ(g.cameras.size(), size_t(kFrames));
    EXPECT_EQ(g.extras["source"], "points/" + branch + "_full.ply");
  }
  // Fewer points: NumPy's choice of the PLY's, with the merge's seed (0 for point_head).
  const auto r = export_glb(live_dir(), "live_budget.glb", "--branch point_head --max-points 500");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto ply = io::read_ply(live_dir() + "/points/point_head_full.ply");
  const auto idx = random::NumpyGenerator(0).choice_without_replacement(int64_t(ply.size()), 500);
  const auto g = read_glb(glb("live_budget.glb"));
  ASSERT_EQ(g.xyz.size(), 1500u);
  for (size_t i = 0; i < idx.size(); ++i) ASSERT_EQ(g.rgb[3 * i], ply.rgb[3 * size_t(idx[i])]) << i;
}

TEST_F(GlbExportTest, WithColmapInOneCall) {
  const auto r = run_longstream("export " + run_dir() + " --colmap " + *root_ + "/both_colmap --glb " + glb("both.glb"),
                                *root_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(*root_ + "/both_colmap/sparse/0/points3D.bin"));
  EXPECT_EQ(read_glb(glb("both.glb")).xyz, io::read_ply(run_dir() + "/points/dpt_unproj_full.ply").xyz);
}

TEST_F(GlbExportTest, ExistingFileIsKeptUnlessOverwriteAndFailuresLeaveNothing) {
  const std::string dir = *root_ + "/own";
  fs::create_directories(dir);
  std::ofstream(dir + "/mine.glb") << "the user's file";
  auto r = run_longstream("export " + run_dir() + " --glb " + dir + "/mine.glb", dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("exists (use --overwrite to replace it)"), std::string::npos) << r.err;
  EXPECT_EQ(read_text(dir + "/mine.glb"), "the user's file");
  r = run_longstream("export " + run_dir() + " --glb " + dir + "/mine.glb --overwrite --frame 1", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(read_glb(dir + "/mine.glb").xyz.size(), 3 * kPixels);
  // Every point filtered out: an error, and neither the file nor a temporary one.
  r = run_longstream("export " + run_dir() + " --glb " + dir + "/none.glb --min-confidence 1e30", dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("no dpt_unproj points to export"), std::string::npos) << r.err;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"mine.glb", "stderr.txt", "stdout.txt"}));
}

TEST_F(GlbExportTest, BadInputIsOneLineAndNonZeroExit) {
  const std::string dir = *root_ + "/bad";
  fs::create_directories(dir);
  struct Case {
    std::string args, message;
  };
  const std::string out = " --glb " + dir + "/x.glb";
  const Case cases[] = {
      {"export " + dir + "/nothing" + out, "not a run output folder"},
      {"export " + run_dir() + out + " --frame 20", "--frame 20: " + run_dir() + " has no such frame (frames 0..19)"},
      {"export " + live_dir() + out + " --frame 2", "written without per-frame files"},
      {"export " + live_dir() + out + " --min-confidence 1", "no depth/dpt/"},
      {"export " + run_dir() + out + " --branch point_head --confidence-percentile 10", "without confidences"},
      {"export " + run_dir() + out + " --branch points", "point_head or dpt_unproj"},
      {"export " + run_dir() + out + " --camera-size 1", "--camera-size needs --cameras"},
      {"export " + run_dir() + out + " --cameras --camera-size -1", "--camera-size must be a number > 0"},
      {"export " + run_dir() + out + " --frame 1 --all-frames", "not both"},
      {"export " + run_dir() + out + " --max-points 0", "--max-points must be >= 1"},
      {"export " + run_dir() + " --glb " + dir + "/no/such/folder/x.glb", "no folder"},
      {"export " + run_dir() + " --glb " + dir, "is a folder"},
      {"export " + run_dir() + " --cameras", "--cameras needs --glb FILE"},
      {"export " + run_dir(), "give --colmap DIR, --glb FILE and/or --mcap FILE"},
  };
  for (const auto& c : cases) {
    const auto r = run_longstream(c.args, dir);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;  // a line (+ usage)
    EXPECT_FALSE(fs::exists(dir + "/x.glb")) << c.args;
  }
}

// three.js r111's GLTFLoader (Debian's libjs-three) in headless chromium: the page loads
// the .glb and writes what it found into the DOM.
TEST_F(GlbExportTest, ThreeJsGltfLoaderInHeadlessChromiumSeesThePointsAndCameras) {
  if (test::chromium_path().empty()) {
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true") FAIL() << "chromium is not installed (apt-get install chromium)";
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium)";
  }
  const std::string three = "/usr/share/javascript/three";
  ASSERT_TRUE(fs::exists(three + "/examples/js/loaders/GLTFLoader.js")) << "apt-get install libjs-three";
  const std::string dir = *root_ + "/browser";
  fs::create_directories(dir);
  auto r = run_longstream("export " + run_dir() + " --glb " + dir + "/scene.glb --cameras --max-points 5000", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ofstream(dir + "/page.html") << R"(<!DOCTYPE html><html><body><pre id="result">pending</pre>
<script src="file://)" << three << R"(/three.min.js"></script>
<script src="file://)" << three << R"(/examples/js/loaders/GLTFLoader.js"></script>
<script>
var out = document.getElementById('result');
new THREE.GLTFLoader().load('scene.glb', function (gltf) {
  gltf.scene.updateMatrixWorld(true);
  var res = {points: 0, colors: 0, cameras: 0, triangles: 0, first: null, first_color: null, normalized: null};
  gltf.scene.traverse(function (o) {
    if (o.isPoints) {
      var pos = o.geometry.attributes.position, col = o.geometry.attributes.color;
      res.points += pos.count;
      res.colors += col.count;
      var p = new THREE.Vector3().fromBufferAttribute(pos, 0).applyMatrix4(o.matrixWorld);
      res.first = [p.x, p.y, p.z];
      res.first_color = [col.getX(0), col.getY(0), col.getZ(0)];  // r111: the raw bytes
      res.normalized = col.normalized;
    } else if (o.isMesh && o.name.indexOf('camera_') === 0) {
      res.cameras += 1;
      res.triangles += o.geometry.index.count / 3;
    }
  });
  out.textContent = 'loaded ' + JSON.stringify(res);
}, undefined, function (e) { out.textContent = 'error ' + e; });
</script></body></html>)";
  const auto run = test::chromium_dump_dom("file://" + dir + "/page.html", std::chrono::seconds(120),
                                           {"--allow-file-access-from-files", "--virtual-time-budget=30000"});
  ASSERT_FALSE(run.timed_out) << run.log;
  ASSERT_EQ(run.exit_code, 0) << run.log;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(run.dom, m, std::regex("loaded (\\{[^<]*\\})"))) << run.dom << "\n" << run.log;
  const auto res = nlohmann::json::parse(m[1].str());
  EXPECT_EQ(res["points"], 5000);
  EXPECT_EQ(res["colors"], 5000);
  EXPECT_EQ(res["cameras"], kFrames);
  EXPECT_EQ(res["triangles"], kFrames * int(io::kFrustumTriangles));
  EXPECT_EQ(res["normalized"], true);  // the bytes are shown as colours in 0..1
  // The first point through the root node: OpenCV (x, y, z) -> glTF (x, -y, -z).
  const auto g = read_glb(dir + "/scene.glb");
  for (size_t a = 0; a < 3; ++a) {
    EXPECT_NEAR(res["first"][a].get<double>(), (a == 0 ? 1 : -1) * double(g.xyz[a]), 1e-6 * (1 + std::fabs(g.xyz[a])));
    EXPECT_EQ(res["first_color"][a], g.rgb[a]);
  }
}

// Blender's own glTF importer (Debian 12's blender 3.4.1, headless): the points, the
// cameras and their parent, the axes through the root node and Blender's Y-up -> Z-up.
TEST_F(GlbExportTest, BlenderImportsThePointsAndCameras) {
  if (std::system("command -v blender > /dev/null 2>&1") != 0) {
    const char* ci = std::getenv("CI");
    if (ci && std::string(ci) == "true") FAIL() << "blender is not installed (apt-get install blender)";
    GTEST_SKIP() << "blender is not installed (apt-get install blender)";
  }
  const std::string dir = *root_ + "/blender";
  fs::create_directories(dir);
  auto r = run_longstream("export " + run_dir() + " --glb " + dir + "/scene.glb --cameras --max-points 5000", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string log = dir + "/blender.log";
  ASSERT_EQ(std::system(("timeout 120 blender -b --factory-startup --python " + std::string(LONGSTREAM_SOURCE_DIR) +
                         "/tests/cli/blender_gltf_import.py -- " + dir + "/scene.glb " + dir + "/blender.json > " + log +
                         " 2>&1")
                            .c_str()),
            0)
      << read_text(log);
  const auto objects = nlohmann::json::parse(read_text(dir + "/blender.json"));
  EXPECT_EQ(objects["world"]["type"], "EMPTY");
  const auto& points = objects["points"];
  EXPECT_EQ(points["type"], "MESH");
  EXPECT_EQ(points["parent"], "world");
  EXPECT_EQ(points["vertices"], 5000);
  EXPECT_EQ(points["polygons"], 0);
  EXPECT_EQ(points["colour_attributes"], nlohmann::json::array({"Col"}));
  // OpenCV (x, y, z) -> glTF (x, -y, -z) -> Blender's Z-up (x, z, -y).
  const auto g = read_glb(dir + "/scene.glb");
  const double expected[3] = {g.xyz[0], g.xyz[2], -double(g.xyz[1])};
  for (size_t a = 0; a < 3; ++a)
    EXPECT_NEAR(points["first_vertex_world"][a].get<double>(), expected[a], 1e-6 * (1 + std::fabs(expected[a])));
  size_t cameras = 0;
  for (const auto& [name, o] : objects.items()) {
    if (name.rfind("camera_", 0) != 0) continue;
    ++cameras;
    EXPECT_EQ(o["parent"], "world") << name;
    EXPECT_EQ(o["vertices"], io::kFrustumVertices) << name;
    EXPECT_EQ(o["polygons"], io::kFrustumTriangles) << name;
    EXPECT_EQ(o["colour_values"], 3 * io::kFrustumTriangles) << name;
  }
  EXPECT_EQ(cameras, size_t(kFrames));
  // The first camera's colour, (40, 60, 255) / 255, through Blender's 8-bit colour storage.
  const auto& first = objects["camera_000000"]["first_colour"];
  EXPECT_NEAR(first[0].get<double>(), 40 / 255.0, 2e-3);
  EXPECT_NEAR(first[1].get<double>(), 60 / 255.0, 2e-3);
  EXPECT_NEAR(first[2].get<double>(), 1.0, 2e-3);
}

}  // namespace
}  // namespace longstream::testing
