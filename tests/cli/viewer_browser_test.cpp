// The viewer in a real browser: Debian's chromium, headless, WebGL on SwiftShader
// (tests/support/headless_chromium.hpp), against `longstream view` and `longstream run --view`
// on ephemeral 127.0.0.1 ports read from their printed URL. Checked: the page reports the
// run's numbers of points, frames and cameras; its screenshot shows the points (not blank);
// a live run's page sees new frames arrive, while two other viewers follow the events;
// path-traversal requests to the running commands are refused. Under CI=true a missing
// chromium fails the test instead of skipping it.
#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <thread>

#include "io/formats/ply_file.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/headless_chromium.hpp"
#include "tests/support/mjpeg_server.hpp"
#include "tests/support/raw_http.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

#define REQUIRE_CHROMIUM()                                                                  \
  do {                                                                                      \
    if (test::chromium_path().empty()) {                                                    \
      const char* ci = std::getenv("CI");                                                   \
      if (ci && std::string(ci) == "true") FAIL() << "chromium is not installed (CI=true)"; \
      GTEST_SKIP() << "chromium is not installed (Debian package chromium)";                \
    }                                                                                       \
  } while (0)

// The port of the first "http://127.0.0.1:PORT/" the process printed on stderr (waits).
int printed_port(CliProcess& p, std::chrono::seconds timeout) {
  const std::regex url(R"(http://127\.0\.0\.1:(\d+)/)");
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end && p.running()) {
    std::smatch m;
    const std::string err = p.err();
    if (std::regex_search(err, m, url)) return std::stoi(m[1].str());
    std::this_thread::sleep_for(50ms);
  }
  ADD_FAILURE() << "no viewer URL printed: " << p.err();
  return -1;
}

// <body ... name="value"> of a dumped DOM, or "" when absent.
std::string body_attribute(const std::string& dom, const std::string& name) {
  std::smatch m;
  const std::regex body_tag(R"(<body[^>]*>)");
  if (!std::regex_search(dom, m, body_tag)) return "";
  const std::string tag = m.str();
  const std::regex attr(name + R"re(="([^"]*)")re");
  return std::regex_search(tag, m, attr) ? m[1].str() : "";
}

long attribute_number(const std::string& dom, const std::string& name) {
  const std::string v = body_attribute(dom, name);
  return v.empty() ? -1 : std::stol(v);
}

const std::vector<std::string> kBudget{"--virtual-time-budget=15000"};

TEST(ViewerBrowser, ShowsAFinishedRunsPointsFramesAndCameras) {
  REQUIRE_CHROMIUM();
  const std::string dir = temp_dir("viewer_browser_run");
  ASSERT_EQ(run_longstream("example --output " + dir + "/frames --frames 6 --width 70 --height 56", dir).code, 0);
  const auto run = run_longstream("run --model " + golden_path("tiny_weights.safetensors") + " --input " + dir +
                                      "/frames --output " + dir + "/out --size 70 --mode streaming --keyframe-stride 2"
                                      " --refresh 3 --quiet",
                                  dir);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_EQ(run.err.find("[vulkan validation]"), std::string::npos) << run.err;
  size_t points = 0;
  for (int k = 0; k < 6; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "/out/points/point_head/frame_%06d.ply", k);
    points += io::read_ply(dir + name).size();
  }
  ASSERT_GT(points, 0u);

  fs::create_directories(dir + "/view");
  CliProcess view("cli/longstream", {"view", dir + "/out", "--port", "0"}, dir + "/view");
  const int port = printed_port(view, 30s);
  ASSERT_GT(port, 0);
  const std::string url = "http://127.0.0.1:" + std::to_string(port) + "/";

  const auto dump = test::chromium_dump_dom(url, 120s, kBudget);
  ASSERT_FALSE(dump.timed_out) << dump.log;
  EXPECT_EQ(body_attribute(dump.dom, "data-ready"), "1") << dump.dom;
  EXPECT_EQ(body_attribute(dump.dom, "data-error"), "") << dump.dom;
  EXPECT_EQ(attribute_number(dump.dom, "data-points"), long(std::min<size_t>(points, 300000)));
  EXPECT_EQ(attribute_number(dump.dom, "data-frames"), 6);
  EXPECT_EQ(attribute_number(dump.dom, "data-cameras"), 6);

  const std::string png = dir + "/viewer.png";
  const auto shot = test::chromium_screenshot(url, png, 1000, 640, 120s, kBudget);
  ASSERT_FALSE(shot.timed_out) << shot.log;
  const cv::Mat img = cv::imread(png, cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty()) << shot.log;
  EXPECT_EQ(img.cols, 1000);
  // The 3D view is right of the 270-pixel panel; its background is #15171c.
  size_t drawn = 0, total = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 280; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);  // BGR
      ++total;
      drawn += std::abs(p[0] - 0x1c) + std::abs(p[1] - 0x17) + std::abs(p[2] - 0x15) > 30;
    }
  EXPECT_GT(double(drawn) / double(total), 0.01) << drawn << " of " << total << " pixels drawn";
  if (const char* keep = std::getenv("LONGSTREAM_VIEWER_SCREENSHOT")) fs::copy_file(png, keep, fs::copy_options::overwrite_existing);

  // The running command serves nothing but its endpoints.
  EXPECT_EQ(http_get(port, "/../summary.json").status, 400);
  EXPECT_EQ(http_get(port, "/%2e%2e/%2e%2e/etc/passwd").status, 400);
  EXPECT_EQ(http_get(port, "/summary.json").status, 404);
  view.signal(SIGINT);
  EXPECT_EQ(view.wait(30s), 0) << view.err();
}

TEST(ViewerBrowser, LiveRunShowsNewFramesArriving) {
  REQUIRE_CHROMIUM();
  const std::string dir = temp_dir("viewer_browser_live");
  MjpegServer source({.fps = 30, .frames = 0});
  CliProcess run("cli/longstream",
                 {"run", "--model", golden_path("tiny_weights.safetensors"), "--input", source.url(), "--output",
                  dir + "/out", "--size", "70", "--mode", "streaming", "--keyframe-stride", "4", "--refresh", "3",
                  "--max-frames", "2000", "--quiet", "--view", "0"},
                 dir);
  const int port = printed_port(run, 60s);
  ASSERT_GT(port, 0);
  // Wait for the first frames (the model loads after the viewer listens).
  size_t frames_at_start = 0;
  for (auto end = std::chrono::steady_clock::now() + 120s; std::chrono::steady_clock::now() < end;) {
    const auto r = http_get(port, "/api/scene");
    if (r.status == 200) frames_at_start = nlohmann::json::parse(r.body)["frames"].size();
    if (frames_at_start >= 1) break;
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_GE(frames_at_start, 1u) << run.err();

  // Two viewers follow the events at the same time, and the page a third.
  std::vector<nlohmann::json> a, b;
  std::thread ta([&] { a = read_sse_frames(port, 4, 90s); });
  std::thread tb([&] { b = read_sse_frames(port, 4, 90s); });
  const auto dump = test::chromium_dump_dom("http://127.0.0.1:" + std::to_string(port) + "/?events=4", 150s, kBudget);
  ta.join();
  tb.join();
  for (const auto* events : {&a, &b}) {
    ASSERT_EQ(events->size(), 4u);
    for (size_t i = 1; i < events->size(); ++i)
      EXPECT_GT((*events)[i]["frame"].get<int>(), (*events)[i - 1]["frame"].get<int>());
    EXPECT_GT(events->back()["fps"].get<double>(), 0);
    EXPECT_GT(events->back()["latency_ms"].get<double>(), 0);
  }
  ASSERT_FALSE(dump.timed_out) << dump.log;
  EXPECT_EQ(body_attribute(dump.dom, "data-error"), "") << dump.dom;
  EXPECT_EQ(attribute_number(dump.dom, "data-events"), 4) << dump.dom;
  EXPECT_GT(attribute_number(dump.dom, "data-latest-frame"), attribute_number(dump.dom, "data-first-frame"));
  EXPECT_GT(attribute_number(dump.dom, "data-frames"), attribute_number(dump.dom, "data-latest-frame"));
  EXPECT_GT(attribute_number(dump.dom, "data-points"), 0);
  EXPECT_EQ(attribute_number(dump.dom, "data-cameras"), attribute_number(dump.dom, "data-frames"));
  // The run went on meanwhile, and its viewer refuses what is not its own.
  const auto scene = nlohmann::json::parse(http_get(port, "/api/scene").body);
  EXPECT_GT(scene["frames"].size(), frames_at_start);
  EXPECT_EQ(http_get(port, "/static/../summary.json").status, 400);

  run.signal(SIGINT);
  EXPECT_EQ(run.wait(60s), 130) << run.err();
  EXPECT_EQ(run.err().find("[vulkan validation]"), std::string::npos) << run.err();
  EXPECT_TRUE(fs::exists(dir + "/out/summary.json"));
}

}  // namespace
}  // namespace longstream::testing
