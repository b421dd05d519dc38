// `longstream run` end to end with the tiny golden model: generated image folders and a
// generated video; files exist, parse, and agree with the engine's procedures run
// in-process on the same preprocessed frames (which are golden-verified elsewhere).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <optional>
#include <sstream>

#include "io/sources/frame_source.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "engine/stream/procedures.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/pattern_frames.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<double>> read_rows(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<double>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::vector<double> r;
    for (double v; ss >> v;) r.push_back(v);
    rows.push_back(r);
  }
  return rows;
}

// What the engine computes in-process for the frames `longstream run` would read.
stream::ProcedureOutputs engine_reference(const std::string& input, const std::string& procedure, int size) {
  auto set = weights::WeightSet::bind(golden_file("tiny_weights.safetensors"));
  model::DeviceWeights weights(shared_context(), set, graph::DType::F32);
  io::FrameSourceOptions so;
  so.size = size;
  auto source = io::open_frame_source(input, so);
  std::vector<float> images;
  int64_t S = 0, H = 0, W = 0;
  while (auto f = source->next()) {
    images.insert(images.end(), f->chw.begin(), f->chw.end());
    H = f->rgb.height;
    W = f->rgb.width;
    ++S;
  }
  stream::ProcedureSettings s;
  s.keyframe_stride = 4;
  s.refresh = 3;
  s.window = 5;
  return stream::run_procedure(shared_context(), weights, procedure, images, S, H, W, s);
}

void expect_outputs_match(const std::string& out, const stream::ProcedureOutputs& ref, int frames) {
  auto poses = read_rows(out + "/poses/abs_pose.txt");
  ASSERT_EQ(int(poses.size()), frames);
  std::vector<float> w2c;
  for (const auto& r : poses) {
    ASSERT_EQ(r.size(), 13u);  // index + R (9) + t (3)
    const int order[12] = {1, 2, 3, 10, 4, 5, 6, 11, 7, 8, 9, 12};
    for (int k : order) w2c.push_back(float(r[size_t(k)]));
  }
  EXPECT_TENSOR_NEAR(w2c, ref.at("extrinsics_w2c"), kGoldenTol, kGoldenTol, "abs_pose.txt");
  auto tum = read_rows(out + "/poses/trajectory_tum.txt");
  ASSERT_EQ(int(tum.size()), frames);
  for (const auto& r : tum) EXPECT_EQ(r.size(), 8u);
  auto kitti = read_rows(out + "/poses/trajectory_kitti.txt");
  ASSERT_EQ(int(kitti.size()), frames);
  for (const auto& r : kitti) EXPECT_EQ(r.size(), 12u);
  std::vector<float> depth;
  for (int i = 0; i < frames; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/depth/dpt/frame_%06d.npy", i);
    auto npy = io::read_npy(out + name);
    ASSERT_EQ(npy.shape, (std::vector<int64_t>{56, 70}));
    depth.insert(depth.end(), npy.values.begin(), npy.values.end());
    std::snprintf(name, sizeof name, "/depth/dpt_plasma/frame_%06d.png", i);
    EXPECT_FALSE(cv::imread(out + name).empty()) << name;
  }
  EXPECT_TENSOR_NEAR(depth, ref.at("depth"), kGoldenTol, kGoldenTol, "depth npy");
  auto cloud = io::read_ply(out + "/points/point_head_full.ply");
  EXPECT_EQ(cloud.xyz.size(), size_t(frames) * 56 * 70 * 3);
  auto summary = nlohmann::json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(summary["frames"], frames);
  EXPECT_TRUE(summary["kernels"].contains("gemm") && summary["kernels"].contains("attention")) << summary.dump();
}

TEST_F(DeviceTest, RunStreamingOnAnImageFolderMatchesTheEngine) {
  const std::string dir = temp_dir("run_stream");
  write_frames(dir + "/frames", 6);
  const std::string weights = golden_path("tiny_weights.safetensors");
  auto r = run_longstream("run --model " + weights + " --input " + dir + "/frames --output " + dir +
                              "/out --mode streaming --keyframe-stride 4 --refresh 3 --size 70 --save-inputs",
                          dir);
  ASSERT_EQ(r.code, 0) << r.err;
  expect_outputs_match(dir + "/out", engine_reference(dir + "/frames", "stream_causal", 70), 6);
  EXPECT_TRUE(fs::exists(dir + "/out/inputs/frame_000005.png"));
  // Saved inputs are the 8-bit frames exactly (no resampling at --size 70).
  cv::Mat a = cv::imread(dir + "/frames/img_003.png"), b = cv::imread(dir + "/out/inputs/frame_000003.png");
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0);
  // A non-empty output folder is refused without --overwrite, accepted with it.
  auto again = run_longstream("run --model " + weights + " --input " + dir + "/frames --output " + dir + "/out --size 70", dir);
  EXPECT_NE(again.code, 0);
  EXPECT_NE(again.err.find("not empty"), std::string::npos) << again.err;
}

TEST_F(DeviceTest, RunBatchOnAVideoMatchesTheEngine) {
  const std::string dir = temp_dir("run_video");
  write_frames(dir + "/frames", 5);
  {
    cv::VideoWriter video(dir + "/clip.avi", cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, cv::Size(70, 56));
    ASSERT_TRUE(video.isOpened());
    for (int f = 0; f < 5; ++f) {
      char name[32];
      std::snprintf(name, sizeof name, "/frames/img_%03d.png", f);
      video.write(cv::imread(dir + name));
    }
  }
  auto r = run_longstream("run --model " + golden_path("tiny_weights.safetensors") + " --input " + dir +
                              "/clip.avi --output " + dir + "/out --mode batch --keyframe-stride 4 --refresh 3 --size 70 --quiet",
                          dir);
  ASSERT_EQ(r.code, 0) << r.err;
  expect_outputs_match(dir + "/out", engine_reference(dir + "/clip.avi", "batch_refresh", 70), 5);
  auto tum = read_rows(dir + "/out/poses/trajectory_tum.txt");
  EXPECT_NEAR(tum[2][0], 0.2, 1e-6);  // video timestamps (10 fps)
}

TEST(RunCommand, BadInputIsOneLineAndNonZeroExit) {
  const std::string dir = temp_dir("run_bad");
  const std::string weights = golden_path("tiny_weights.safetensors");
  fs::create_directories(dir + "/empty");
  struct Case {
    std::string args, message;
  } cases[] = {
      {"run --model " + weights + " --input " + dir + "/empty --output " + dir + "/o1", "empty"},
      {"run --model " + dir + "/missing.safetensors --input " + dir + "/empty --output " + dir + "/o2", "missing.safetensors"},
      {"run --model " + weights + " --input " + dir + "/nothing.mp4 --output " + dir + "/o3", "nothing.mp4"},
      {"run --input x --output y", "exactly one of --model"},
      {"run --model " + weights + " --input " + dir + " --output " + dir + "/o4 --mode fast", "--mode"},
      {"run --bogus", "unknown option"},
  };
  for (const auto& c : cases) {
    auto r = run_longstream(c.args, dir);
    EXPECT_NE(r.code, 0) << c.args;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.args << "\n" << r.err;
    EXPECT_EQ(r.err.find("terminate called"), std::string::npos) << r.err;
  }
  // A corrupt frame in the middle of a folder stops the run naming the file.
  write_frames(dir + "/frames", 3);
  std::ofstream(dir + "/frames/img_001.png") << "not a png";
  auto r = run_longstream("run --model " + weights + " --input " + dir + "/frames --output " + dir + "/o5 --size 70", dir);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("img_001.png"), std::string::npos) << r.err;
}

TEST(RunCommand, HelpAndVersion) {
  const std::string dir = temp_dir("run_help");
  for (const char* cmd : {"run", "verify", "devices", "convert", "eval", "example"}) {
    auto r = run_longstream(std::string(cmd) + " --help", dir);
    EXPECT_EQ(r.code, 0) << cmd;
    EXPECT_NE(r.out.find("usage: longstream"), std::string::npos) << cmd;
  }
  EXPECT_EQ(run_longstream("--version", dir).code, 0);
  auto devices = run_longstream("devices", dir);
  EXPECT_EQ(devices.code, 0);
  for (const char* limit : {"maxStorageBufferRange", "maxMemoryAllocationSize", "maxComputeSharedMemorySize",
                            "subgroup size", "shaderFloat16", "cooperative matrix", "memory heap"})
    EXPECT_NE(devices.out.find(limit), std::string::npos) << limit;
  EXPECT_EQ(run_longstream("frobnicate", dir).code, 2);
}

TEST(VerifyCommand, PassesOnTheGoldenFiles) {
  const std::string dir = temp_dir("verify");
  auto r = run_longstream("verify --weights " + golden_path("tiny_weights.safetensors") + " --io " +
                              golden_path("tiny_io.safetensors") + " --dump " + dir + "/dump.safetensors",
                          dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("\nPASS"), std::string::npos) << r.out;
  auto dump = weights::SafetensorsFile::open(dir + "/dump.safetensors");
  EXPECT_TRUE(dump.has("stream_window/world_points"));
  EXPECT_EQ(dump.tensor("full/depth").shape, golden_file("tiny_io.safetensors").tensor("full/depth").shape);
}

// --kernels forces kernel families end to end: the GPU families (shared-memory tiles) and
// the portable ones without subgroups reproduce the golden outputs on this device too.
TEST(VerifyCommand, PassesWithForcedKernelFamilies) {
  const std::string dir = temp_dir("verify_kernels");
  for (const char* kernels : {"gemm=tiled,attention=tiled,norm=shared", "subgroups=off,attention=tiled-nosubgroups"}) {
    auto r = run_longstream(std::string("verify --kernels ") + kernels + " --weights " +
                                golden_path("tiny_weights.safetensors") + " --io " + golden_path("tiny_io.safetensors"),
                            dir);
    EXPECT_EQ(r.code, 0) << kernels << "\n" << r.out << r.err;
    EXPECT_NE(r.out.find("\nPASS"), std::string::npos) << kernels << "\n" << r.out;
  }
  auto bad = run_longstream("verify --kernels gemm=fast --weights " + golden_path("tiny_weights.safetensors") + " --io " +
                                golden_path("tiny_io.safetensors"),
                            dir);
  EXPECT_EQ(bad.code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("unknown value 'fast' (allowed: regblock, regblock-texel, regblock-nosubgroups, tiled, coopmat, coopmat-emulated)"),
            std::string::npos)
      << bad.err;
  // The tensor-core GEMM: on a device without it (every CI device) one line naming what is
  // missing; where it passed its self-test, errors reported as f16 inputs.
  auto coopmat = run_longstream("verify --kernels gemm=coopmat --weights " + golden_path("tiny_weights.safetensors") +
                                    " --io " + golden_path("tiny_io.safetensors"),
                                dir);
  if (coopmat.code != 0) {
    EXPECT_EQ(coopmat.code, 1) << coopmat.out << coopmat.err;
    EXPECT_NE(coopmat.err.find("(gemm=coopmat): "), std::string::npos) << coopmat.err;
  } else {
    EXPECT_NE(coopmat.out.find("with f16 GEMM inputs (cooperative matrices)"), std::string::npos) << coopmat.out;
  }
}

// Where f16 storage is unavailable (here: switched off by LONGSTREAM_FORCE_FP32), asking
// for f16 weights or caches is a clear error, not an invalid pipeline.
TEST(VerifyCommand, F16WithoutF16StorageIsAClearError) {
  const std::string dir = temp_dir("verify_no_f16");
  setenv("LONGSTREAM_FORCE_FP32", "1", 1);
  for (const char* option : {"--weights-dtype f16", "--kv-dtype f16"}) {
    auto r = run_longstream(std::string("verify ") + option + " --weights " + golden_path("tiny_weights.safetensors") +
                                " --io " + golden_path("tiny_io.safetensors"),
                            dir);
    EXPECT_EQ(r.code, 1) << option << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find("f16 storage is disabled by the kernel policy (LONGSTREAM_FORCE_FP32"), std::string::npos) << r.err;
  }
  unsetenv("LONGSTREAM_FORCE_FP32");
}

// f16 K/V caches: the errors are reported ("above" the f32 bound), the exit status is 0;
// a dtype other than f32/f16 is a usage error.
TEST(VerifyCommand, ReportsF16KvCaches) {
  const std::string dir = temp_dir("verify_f16kv");
  // --max-error 1e-2 bounds it (f16 caches cost ~1e-4 of max|ref|, docs/numerics.md).
  auto r = run_longstream("verify --kv-dtype f16 --max-error 1e-2 --weights " + golden_path("tiny_weights.safetensors") +
                              " --io " + golden_path("tiny_io.safetensors"),
                          dir);
  EXPECT_EQ(r.code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("with f16 K/V caches"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("all within --max-error"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stream_causal/depth"), std::string::npos) << r.out;
  auto bad = run_longstream("verify --kv-dtype f8 --weights " + golden_path("tiny_weights.safetensors") + " --io " +
                                golden_path("tiny_io.safetensors"),
                            dir);
  EXPECT_EQ(bad.code, 2) << bad.out << bad.err;
  EXPECT_NE(bad.err.find("--kv-dtype must be f32, f16 or int8"), std::string::npos) << bad.err;
}

// Int8 K/V caches through every golden procedure, with f32 and with f16 weights, within
// --max-error 2e-2 (the bound of Int8KvProcedureTest; docs/numerics.md, "int8 K/V caches").
TEST(VerifyCommand, Int8KvCachesWithinTheirBound) {
  const std::string dir = temp_dir("verify_int8kv");
  const std::string files =
      " --weights " + golden_path("tiny_weights.safetensors") + " --io " + golden_path("tiny_io.safetensors");
  for (const std::string weights : {"f32", "f16"}) {
    auto r = run_longstream("verify --kv-dtype int8 --weights-dtype " + weights + " --max-error 2e-2" + files, dir);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find(weights == "f32" ? "with int8 K/V caches" : "with f16 weights, int8 K/V caches"),
              std::string::npos)
        << r.out;
    EXPECT_NE(r.out.find("all within --max-error"), std::string::npos) << r.out;
    for (const char* proc : {"full/", "batch_refresh/", "stream_causal/", "stream_window/"})
      EXPECT_NE(r.out.find(std::string(proc) + "depth"), std::string::npos) << proc << "\n" << r.out;
  }
}

// A device without 8-bit storage buffers (SwiftShader) refuses int8 caches with one line
// naming the feature, before any work.
TEST(VerifyCommand, Int8KvWithout8BitStorageIsAClearError) {
  const char* icd = "/usr/lib/chromium/vk_swiftshader_icd.json";
  if (access(icd, R_OK) != 0) GTEST_SKIP() << icd << " missing (package chromium-common)";
  const std::string dir = temp_dir("verify_int8kv_swiftshader");
  const char* names[] = {"VK_ICD_FILENAMES", "LONGSTREAM_DEVICE"};
  std::optional<std::string> before[2];
  for (int i = 0; i < 2; ++i)
    if (const char* v = std::getenv(names[i])) before[i] = v;
  setenv(names[0], icd, 1);
  setenv(names[1], "SwiftShader", 1);
  auto r = run_longstream("verify --kv-dtype int8 --weights " + golden_path("tiny_weights.safetensors") + " --io " +
                              golden_path("tiny_io.safetensors"),
                          dir);
  for (int i = 0; i < 2; ++i) before[i] ? setenv(names[i], before[i]->c_str(), 1) : unsetenv(names[i]);
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("--kv-dtype int8: SwiftShader"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lacks storageBuffer8BitAccess (8-bit storage buffers); use --kv-dtype f16 or f32"),
            std::string::npos)
      << r.err;
}

// --max-error makes an f16 run decisive: 1e-7 is below what f16 caches cost, so the run fails
// (exit 1, the outputs named; ReportsF16KvCaches passes at 1e-2); a bound outside (0, 1) is a
// usage error.
TEST(VerifyCommand, MaxErrorBoundsF16Runs) {
  const std::string dir = temp_dir("verify_max_error");
  const std::string files =
      " --weights " + golden_path("tiny_weights.safetensors") + " --io " + golden_path("tiny_io.safetensors");
  auto over = run_longstream("verify --kv-dtype f16 --max-error 1e-7" + files, dir);
  EXPECT_EQ(over.code, 1) << over.out << over.err;
  EXPECT_NE(over.out.find("FAIL (over --max-error)"), std::string::npos) << over.out;
  EXPECT_NE(over.out.find("FAIL with f16 K/V caches"), std::string::npos) << over.out;
  for (const char* bad_value : {"0", "1.5", "x"}) {
    auto bad = run_longstream(std::string("verify --max-error ") + bad_value + files, dir);
    EXPECT_EQ(bad.code, 2) << bad_value << ": " << bad.out << bad.err;
    EXPECT_NE(bad.err.find("--max-error"), std::string::npos) << bad.err;
  }
}

}  // namespace
}  // namespace longstream::testing
