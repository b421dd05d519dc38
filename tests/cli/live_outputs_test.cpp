// The pieces of a live run that need no device: latency percentiles, the JSON result
// line, the --results writer (file, FIFO, a reader that goes away), the reservoir-sampled
// merged cloud, and the trajectory plot's layout (nothing under the legend, nothing cut).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <thread>

#include "cli/latency_stats.hpp"
#include "io/formats/merged_point_cloud.hpp"
#include "io/formats/ply_file.hpp"
#include "io/formats/result_line.hpp"
#include "io/formats/results_stream.hpp"
#include "io/writers/trajectory_plot.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

TEST(LatencyStats, PercentilesInterpolateAsNumPy) {
  cli::LatencyStats s;
  EXPECT_EQ(s.percentile(50), 0);
  for (double v : {40.0, 10.0, 30.0, 20.0}) s.add(v);
  EXPECT_DOUBLE_EQ(s.percentile(50), 25.0);    // numpy.percentile([10, 20, 30, 40], 50)
  EXPECT_DOUBLE_EQ(s.percentile(95), 38.5);    // 30 + 0.85 * 10
  EXPECT_DOUBLE_EQ(s.percentile(0), 10.0);
  EXPECT_DOUBLE_EQ(s.max(), 40.0);
  EXPECT_DOUBLE_EQ(s.mean(), 25.0);
  const auto j = s.to_json();
  EXPECT_EQ(j["frames"], 4);
  EXPECT_DOUBLE_EQ(j["p95_ms"].get<double>(), 38.5);
}

// c2w is the inverse of the w2c: a camera at (1, 2, 3) turned 90 degrees about y.
TEST(ResultLine, HoldsTheCameraToWorldMotionAndTheIntrinsics) {
  io::FrameResult f;
  f.index = 4;
  f.source_index = 17;
  f.stem = "frame_000017";
  f.timestamp = 0.5;
  f.is_keyframe = true;
  // R_w2c = Ry(90)^T; t = -R_w2c * position.
  f.w2c.R = {0, 0, -1, 0, 1, 0, 1, 0, 0};
  f.w2c.t = {3, -2, -1};
  f.intrinsics = {100, 90, 35, 28};
  f.width = 70;
  f.height = 56;
  f.scale = 2.5f;
  const auto j = nlohmann::json::parse(io::result_line(f, 12.5).dump());
  EXPECT_EQ(j["frame"], 4);
  EXPECT_EQ(j["source_frame"], 17);
  EXPECT_EQ(j["name"], "frame_000017");
  EXPECT_EQ(j["keyframe"], true);
  EXPECT_DOUBLE_EQ(j["latency_ms"].get<double>(), 12.5);
  EXPECT_DOUBLE_EQ(j["scale"].get<double>(), 2.5);
  const double want[4][4] = {{0, 0, 1, 1}, {0, 1, 0, 2}, {-1, 0, 0, 3}, {0, 0, 0, 1}};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(j["c2w"][r][c].get<double>(), want[r][c], 1e-12) << r << "," << c;
  EXPECT_EQ(j["intrinsics"]["fx"], 100.0);
  EXPECT_EQ(j["intrinsics"]["cy"], 28.0);
  EXPECT_EQ(j["intrinsics"]["width"], 70);
  // The key order of the documented line.
  EXPECT_EQ(io::result_line(f, 12.5).dump().rfind("{\"frame\":4,\"source_frame\":17,", 0), 0u);
}

TEST(ResultsStream, WritesOneFlushedLinePerCallAndRefusesToOverwrite) {
  const std::string dir = temp_dir("results_file");
  const std::string path = dir + "/results.jsonl";
  {
    io::ResultsStream r;
    r.open(path, false);
    r.write({{"frame", 0}});
    // Flushed: readable before the next line or close.
    EXPECT_EQ(read_text(path), "{\"frame\":0}\n");
    r.write({{"frame", 1}});
    EXPECT_EQ(r.lines(), 2u);
  }
  EXPECT_EQ(read_text(path), "{\"frame\":0}\n{\"frame\":1}\n");
  EXPECT_THROW(io::ResultsStream::check_target(path, false), std::runtime_error);
  EXPECT_NO_THROW(io::ResultsStream::check_target(path, true));
  EXPECT_THROW(io::ResultsStream::check_target(dir, true), std::runtime_error);
  EXPECT_NO_THROW(io::ResultsStream::check_target("-", false));
}

// A FIFO is written into; when its reader goes away the stream stops with a message
// instead of killing the process (SIGPIPE is what StopSignal ignores in `run`).
TEST(ResultsStream, WritesIntoAFifoAndSurvivesItsReaderLeaving) {
  const std::string fifo = temp_dir("results_fifo") + "/results.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] {
    std::ifstream in(fifo);
    std::getline(in, got);
  });  // reads one line, then closes its end
  struct sigaction ignore {}, old {};
  ignore.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ignore, &old);
  io::ResultsStream r;
  EXPECT_NO_THROW(io::ResultsStream::check_target(fifo, false));
  r.open(fifo, false);
  r.write({{"frame", 0}});
  reader.join();
  for (int i = 1; i < 100 && r.ok(); ++i) r.write({{"frame", i}});
  sigaction(SIGPIPE, &old, nullptr);
  EXPECT_EQ(got, "{\"frame\":0}");
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.error(), "the reader closed it");
}

// Live runs: the merged cloud is a uniform sample of everything offered, bounded in
// memory, with no spill file, in arrival order.
TEST(MergedPointCloud, ReservoirKeepsABoundedSampleInArrivalOrder) {
  const std::string dir = temp_dir("reservoir");
  const size_t budget = 500, n = 20000;
  io::MergedPointCloud cloud(budget, 0, 7, dir + "/spill", io::MergedSelection::Reservoir);
  for (size_t start = 0; start < n; start += 1000) {  // 20 "frames" of 1000 points
    std::vector<float> xyz;
    std::vector<uint8_t> rgb;
    for (size_t i = start; i < start + 1000; ++i) {
      xyz.insert(xyz.end(), {float(i), 0.f, 1.f});
      rgb.insert(rgb.end(), {uint8_t(i % 251), 0, 0});
    }
    cloud.add(xyz, rgb, {}, {});
  }
  EXPECT_FALSE(fs::exists(dir + "/spill"));
  EXPECT_EQ(cloud.offered(), n);
  EXPECT_EQ(cloud.size(), budget);
  cloud.write(dir + "/cloud");
  const auto ply = io::read_ply(dir + "/cloud.ply");
  ASSERT_EQ(ply.size(), budget);
  size_t late = 0;
  for (size_t k = 0; k < budget; ++k) {
    const size_t i = size_t(ply.xyz[3 * k]);
    if (k) {
      EXPECT_LT(ply.xyz[3 * (k - 1)], ply.xyz[3 * k]) << "arrival order";
    }
    EXPECT_EQ(ply.rgb[3 * k], uint8_t(i % 251)) << "colour travels with its point";
    late += i >= n / 2;
  }
  // Uniform: about half the sample from the second half (binomial sd ~11 of 250).
  EXPECT_NEAR(double(late), budget / 2.0, 60);
}

// Every plotted point (and its marker) inside the image and off the legend, for the
// README example's shape (the start at the top, where the legend was) and random walks.
void expect_clear_layout(const io::TrajectoryPlot& plot) {
  const auto l = io::layout_trajectory_plot(plot);
  const auto& g = l.legend;
  const auto& d = l.data;
  ASSERT_TRUE(d.x0 >= 0 && d.y0 >= 0 && d.x1 <= l.size && d.y1 <= l.size);
  ASSERT_TRUE(g.x0 >= 0 && g.y0 >= 0 && g.x1 <= l.size && g.y1 <= l.size);
  EXPECT_LE(g.y1, d.y0) << "legend above the data area";
  const int r = l.marker_radius;
  for (const auto* pts : {&l.ground_truth_px, &l.prediction_px})
    for (const auto& p : *pts) {
      EXPECT_TRUE(d.contains(p[0] - r, p[1] - r) && d.contains(p[0] + r, p[1] + r)) << p[0] << "," << p[1];
      for (int dy = -r; dy <= r; dy += r)
        for (int dx = -r; dx <= r; dx += r) EXPECT_FALSE(g.contains(p[0] + dx, p[1] + dy)) << p[0] << "," << p[1];
    }
}

TEST(TrajectoryPlot, NoPointUnderTheLegendOrOutsideTheFrame) {
  io::TrajectoryPlot readme;  // starts top right and heads down and left, as the example's
  readme.prediction_label = "prediction";
  for (int i = 0; i < 12; ++i) readme.prediction.push_back({1.0 - 0.05 * i, 0, 2.0 - 0.2 * i});
  expect_clear_layout(readme);
  std::mt19937 rng(3);
  std::normal_distribution<double> step(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    io::TrajectoryPlot p;
    std::array<double, 3> pos{step(rng) * 100, 0, step(rng) * 100};
    for (int i = 0; i < 50; ++i) {
      p.prediction.push_back(pos);
      p.ground_truth.push_back({pos[0] + 0.1 * step(rng), 0, pos[2] + 0.1 * step(rng)});
      pos[0] += step(rng) * (trial % 2 ? 0.01 : 3);
      pos[2] += step(rng);
    }
    p.size_px = trial % 3 ? 800 : 300;
    expect_clear_layout(p);
  }
  io::TrajectoryPlot single;  // one point, and a straight line along z
  single.prediction = {{5, 0, 5}};
  expect_clear_layout(single);
  single.prediction.push_back({5, 0, 9});
  expect_clear_layout(single);
}

// In the written PNG the start marker of the README shape is drawn, in the prediction's
// colour, where the layout puts it (not painted over by the legend).
TEST(TrajectoryPlot, TheStartMarkerIsVisibleInThePng) {
  io::TrajectoryPlot plot;
  plot.prediction_label = "prediction";
  for (int i = 0; i < 12; ++i) plot.prediction.push_back({1.0 - 0.05 * i, 0, 2.0 - 0.2 * i});
  const std::string path = temp_dir("trajectory_png") + "/t.png";
  io::write_trajectory_plot(path, plot);
  const cv::Mat img = cv::imread(path);
  ASSERT_EQ(img.rows, 800);
  const auto l = io::layout_trajectory_plot(plot);
  const auto start = l.prediction_px.front();
  const cv::Vec3b px = img.at<cv::Vec3b>(start[1], start[0]);
  EXPECT_EQ(px, cv::Vec3b(40, 39, 214)) << "BGR of the prediction colour";
  const auto end = l.prediction_px.back();
  EXPECT_EQ(img.at<cv::Vec3b>(end[1], end[0]), cv::Vec3b(40, 39, 214));
}

// Unusable live sources fail before any device work: one line naming the source.
TEST(RunLiveErrors, AnUnopenableSourceIsOneLineNamingIt) {
  const std::string dir = temp_dir("run_live_errors");
  const std::string weights = golden_path("tiny_weights.safetensors");
  for (const std::string input : {"/dev/video99", "97", "http://127.0.0.1:1/none.mjpg"}) {
    auto r = run_longstream("run --model " + weights + " --input " + input + " --output " + dir + "/out", dir);
    EXPECT_EQ(r.code, 1) << input;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.err.rfind("longstream run: error: " + input + ": ", 0), 0u) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out")) << "nothing written";
  }
  auto r = run_longstream("run --model " + weights + " --input 3 --output " + dir + "/out --frame-files maybe", dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--frame-files must be auto, yes or no"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace longstream::testing
