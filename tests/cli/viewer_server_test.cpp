// The viewer's server and scenes without a browser or a device: a run folder written by the
// real SequenceWriter, served on an ephemeral 127.0.0.1 port and asked over a plain socket.
// Checked: the scene JSON, the binary points (values, budget, confidence threshold), the
// previews, refusals (path traversal, other methods, foreign Host headers, bad parameters),
// a run without per-frame files, and the live scene: events to two clients at once, a
// client that never reads holding nothing up, and bounded memory.
#include <gtest/gtest.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <thread>

#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "cli/viewer/live_scene.hpp"
#include "cli/viewer/run_folder_scene.hpp"
#include "cli/viewer/viewer_server.hpp"
#include "tests/cli/viewer_test_run.hpp"
#include "tests/support/cli_process.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/raw_http.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;
namespace viewer = cli::viewer;
using namespace std::chrono_literals;

struct DecodedPoints {
  uint32_t count = 0, matched = 0;
  std::vector<float> xyz;
  std::vector<uint8_t> rgb;
};

DecodedPoints decode(const std::string& body) {
  DecodedPoints d;
  EXPECT_GE(body.size(), 16u);
  if (body.size() < 16) return d;
  EXPECT_EQ(body.substr(0, 4), "LSP1");
  std::memcpy(&d.count, body.data() + 4, 4);
  std::memcpy(&d.matched, body.data() + 8, 4);
  EXPECT_EQ(body.size(), 16 + size_t(d.count) * 12 + (size_t(d.count) * 3 + 3) / 4 * 4);
  d.xyz.resize(size_t(d.count) * 3);
  d.rgb.resize(size_t(d.count) * 3);
  std::memcpy(d.xyz.data(), body.data() + 16, d.xyz.size() * 4);
  std::memcpy(d.rgb.data(), body.data() + 16 + d.xyz.size() * 4, d.rgb.size());
  return d;
}

viewer::ThreeJs fake_three() { return {"/* three */", "/* orbit */"}; }

std::unique_ptr<viewer::ViewerServer> serve(std::shared_ptr<const viewer::Scene> scene) {
  return std::make_unique<viewer::ViewerServer>(std::move(scene), fake_three(), viewer::ServerOptions{"127.0.0.1", 0});
}

TEST(ViewerServer, ServesTheRunFolderSceneAndItsPoints) {
  const std::string dir = temp_dir("viewer_server_scene") + "/out";
  const TestRun t;
  write_test_run(dir, t);
  auto server = serve(std::make_shared<viewer::RunFolderScene>(dir));
  const int port = server->port();
  ASSERT_GT(port, 0);

  const auto page = http_get(port, "/");
  EXPECT_EQ(page.status, 200);
  EXPECT_NE(page.body.find("/three/three.min.js"), std::string::npos);
  EXPECT_NE(page.head.find("Content-Security-Policy"), std::string::npos);
  EXPECT_EQ(http_get(port, "/three/three.min.js").body, "/* three */");
  EXPECT_EQ(http_get(port, "/viewer.js").status, 200);

  const auto scene = nlohmann::json::parse(http_get(port, "/api/scene").body);
  EXPECT_EQ(scene["mode"], "run");
  ASSERT_EQ(scene["frames"].size(), 3u);
  EXPECT_EQ(scene["width"], 8);
  EXPECT_EQ(scene["summary"]["fps"], 12.5);
  EXPECT_EQ(scene["branches"]["point_head"]["points"], 3 * 48);
  EXPECT_EQ(scene["branches"]["dpt_unproj"]["confidence"], true);
  EXPECT_TRUE(scene["unavailable"].empty()) << scene["unavailable"].dump();
  // Camera 2 sits at x = 2 (c2w translation column).
  EXPECT_DOUBLE_EQ(scene["frames"][2]["c2w"][3].get<double>(), 2.0);
  EXPECT_EQ(scene["frames"][1]["points"]["dpt_unproj"], 48);

  // One frame: exactly its PLY, in order.
  const auto one = decode(http_get(port, "/api/points?branch=dpt_unproj&frame=1&budget=1000").body);
  const auto ply = io::read_ply(dir + "/points/dpt_unproj/frame_000001.ply");
  ASSERT_EQ(one.count, 48u);
  EXPECT_EQ(one.xyz, ply.xyz);
  EXPECT_EQ(one.rgb, ply.rgb);
  // All frames, then a budget, then the confidence threshold (depth confidence (p mod 10)/2
  // >= 3 keeps p mod 10 in {6..9}: 4 + 4 + 4 + 4 + 2 = 18 of the 48 pixels per frame).
  EXPECT_EQ(decode(http_get(port, "/api/points?branch=point_head&frame=all&budget=1000").body).count, 144u);
  const auto budget = decode(http_get(port, "/api/points?branch=point_head&budget=50").body);
  EXPECT_EQ(budget.count, 50u);
  EXPECT_EQ(budget.matched, 144u);
  const auto conf = decode(http_get(port, "/api/points?branch=dpt_unproj&min_conf=3&budget=1000").body);
  EXPECT_EQ(conf.count, 3u * 18u);
  const auto conf_file = io::read_npy(dir + "/points/dpt_unproj_conf/frame_000000.npy");
  ASSERT_EQ(conf_file.values.size(), 48u);
  EXPECT_EQ(conf_file.values[7], 3.5);

  // The previews are the run's PNG files.
  EXPECT_EQ(http_get(port, "/api/frame/2/rgb.png").body, read_text(dir + "/images/rgb/frame_000002.png"));
  EXPECT_EQ(http_get(port, "/api/frame/0/depth.png").body, read_text(dir + "/depth/dpt_plasma/frame_000000.png"));
  EXPECT_EQ(http_get(port, "/api/frame/9/rgb.png").status, 404);
  EXPECT_EQ(http_get(port, "/api/events").status, 404);  // a finished run has no events
}

TEST(ViewerServer, RefusesEverythingButItsOwnEndpoints) {
  const std::string dir = temp_dir("viewer_server_refusals") + "/out";
  write_test_run(dir, TestRun{});
  auto server = serve(std::make_shared<viewer::RunFolderScene>(dir));
  const int port = server->port();
  const std::string passwd = read_text("/etc/passwd").substr(0, 8);
  for (const char* path : {"/../../etc/passwd", "/%2e%2e/%2e%2e/etc/passwd", "/static/../summary.json",
                           "/api/frame/0/../../summary.json", "/%2Fetc%2Fpasswd", "//etc/passwd", "/summary.json",
                           "/poses/abs_pose.txt", "/points/", "/etc/passwd", "/api/frame/1/rgb.png%00",
                           "/..%2f..%2fetc%2fpasswd", "/viewer.js/../summary.json"}) {
    const auto r = http_get(port, path);
    EXPECT_GE(r.status, 400) << path;
    EXPECT_LT(r.status, 500) << path;
    EXPECT_EQ(r.body.find("\"frames\""), std::string::npos) << path;
    if (!passwd.empty()) {
      EXPECT_EQ(r.body.find(passwd), std::string::npos) << path;
    }
  }
  EXPECT_EQ(http_get(port, "/../../etc/passwd").status, 400);
  EXPECT_EQ(http_get(port, "/summary.json").status, 404);
  EXPECT_EQ(raw_http(port, "POST /api/scene HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Length: 0\r\nConnection: close\r\n\r\n")
                .status,
            405);
  // DNS rebinding: a page of another site that resolves to 127.0.0.1 gets nothing.
  EXPECT_EQ(raw_http(port, "GET /api/scene HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n").status, 403);
  // Malformed requests and parameters: 4xx with one line saying why.
  EXPECT_EQ(raw_http(port, "NONSENSE\r\n\r\n").status / 100, 4);
  const auto bad_budget = http_get(port, "/api/points?budget=lots");
  EXPECT_EQ(bad_budget.status, 400);
  EXPECT_NE(bad_budget.body.find("budget"), std::string::npos);
  EXPECT_EQ(http_get(port, "/api/points?branch=colmap").status, 400);
  EXPECT_EQ(http_get(port, "/api/points?min_conf=-1").status, 400);
  EXPECT_EQ(http_get(port, "/api/points?frame=-3").status, 400);
  const auto missing = http_get(port, "/api/points?frame=7");
  EXPECT_EQ(missing.status, 404);
  EXPECT_NE(missing.body.find("no frame 7"), std::string::npos);
  // And it still serves after all that.
  EXPECT_EQ(http_get(port, "/api/scene").status, 200);
}

TEST(ViewerServer, ARunWithoutPerFrameFilesSaysWhatIsMissing) {
  const std::string dir = temp_dir("viewer_server_no_frame_files") + "/out";
  write_test_run(dir, TestRun{.frames = 2, .frame_files = false});
  auto server = serve(std::make_shared<viewer::RunFolderScene>(dir));
  const int port = server->port();
  const auto scene = nlohmann::json::parse(http_get(port, "/api/scene").body);
  EXPECT_EQ(scene["branches"]["point_head"]["per_frame"], false);
  EXPECT_EQ(scene["branches"]["point_head"]["available"], true);
  EXPECT_EQ(scene["branches"]["point_head"]["confidence"], false);
  const std::string notes = scene["unavailable"].dump();
  EXPECT_NE(notes.find("no per-frame points"), std::string::npos) << notes;
  EXPECT_NE(notes.find("RGB previews"), std::string::npos) << notes;
  EXPECT_NE(notes.find("depth previews"), std::string::npos) << notes;
  // All frames come from the merged cloud, exactly.
  const auto all = decode(http_get(port, "/api/points?branch=point_head").body);
  EXPECT_EQ(all.xyz, io::read_ply(dir + "/points/point_head_full.ply").xyz);
  EXPECT_EQ(http_get(port, "/api/points?frame=0").status, 404);
  const auto conf = http_get(port, "/api/points?min_conf=1");
  EXPECT_EQ(conf.status, 409);
  EXPECT_NE(conf.body.find("no confidences"), std::string::npos);
  EXPECT_EQ(http_get(port, "/api/frame/0/rgb.png").status, 404);
}

TEST(ViewerServer, LiveEventsReachTwoViewersAndASlowOneHoldsNothingUp) {
  auto scene = std::make_shared<viewer::LiveScene>("live", io::PointFilter{});
  auto server = serve(scene);
  const int port = server->port();
  // A viewer that connects and never reads: the server's writes to it fill its socket
  // buffers, and only its own thread waits.
  const int stuck = connect_localhost(port);
  send_text(stuck, "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  const TestRun t{.frames = 40, .height = 60, .width = 80};
  std::vector<nlohmann::json> a, b;
  bool a_ended = false, b_ended = false;
  std::thread ta([&] { a = read_sse_frames(port, 1000, 30s, &a_ended); });
  std::thread tb([&] { b = read_sse_frames(port, 1000, 30s, &b_ended); });
  std::this_thread::sleep_for(300ms);  // both connected
  double slowest_ms = 0;
  for (int k = 0; k < t.frames; ++k) {
    const auto frame = test_frame(t, k);
    const auto start = std::chrono::steady_clock::now();
    scene->add_frame(frame, {10.0, 5.0 + k, 0});
    slowest_ms = std::max(slowest_ms, std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    std::this_thread::sleep_for(20ms);
  }
  scene->finish({{"frames", t.frames}});
  ta.join();
  tb.join();
  ::close(stuck);
  for (const auto* events : {&a, &b}) {
    ASSERT_GE(events->size(), 5u);
    for (size_t i = 1; i < events->size(); ++i)
      EXPECT_GE((*events)[i]["frame"].get<int>(), (*events)[i - 1]["frame"].get<int>());
    EXPECT_EQ(events->back()["frame"], t.frames - 1);
    EXPECT_EQ(events->back()["frames"], t.frames);
  }
  EXPECT_TRUE(a_ended);
  EXPECT_TRUE(b_ended);
  EXPECT_LT(slowest_ms, 200) << "add_frame waited for a viewer";
  // Only the newest frame's images are kept.
  EXPECT_EQ(http_get(port, "/api/frame/39/rgb.png").status, 200);
  EXPECT_EQ(http_get(port, "/api/frame/38/rgb.png").status, 404);
  const auto one = decode(http_get(port, "/api/points?frame=39&budget=100000").body);
  EXPECT_EQ(one.count, 4800u);
  server->stop();
}

TEST(ViewerServer, LiveSceneMemoryIsBounded) {
  viewer::LiveScene scene("live", io::PointFilter{});
  const TestRun t{.frames = 1, .height = 150, .width = 200};  // 30,000 points a frame
  auto frame = test_frame(t, 0);
  const size_t frames = viewer::LiveScene::kMaxPoints / viewer::LiveScene::kPointsPerFrame + 10;
  for (size_t k = 0; k < frames; ++k) {
    frame.index = int64_t(k);
    scene.add_frame(frame, {});
  }
  const auto d = scene.describe();
  EXPECT_EQ(d["frames"].size(), frames);
  EXPECT_LE(d["branches"]["point_head"]["points"].get<size_t>(), viewer::LiveScene::kMaxPoints);
  EXPECT_GE(d["branches"]["point_head"]["points"].get<size_t>(),
            viewer::LiveScene::kMaxPoints - viewer::LiveScene::kPointsPerFrame);
  // The oldest frames' points went first.
  EXPECT_EQ(d["frames"][0]["points"]["point_head"], 0);
  EXPECT_EQ(d["frames"][frames - 1]["points"]["point_head"], viewer::LiveScene::kPointsPerFrame);
}

TEST(ViewCommand, BadInputIsOneErrorLine) {
  const std::string dir = temp_dir("view_command_errors");
  auto not_run = run_longstream("view " + dir, dir);
  EXPECT_EQ(not_run.code, 1);
  EXPECT_NE(not_run.err.find("not a run output folder"), std::string::npos) << not_run.err;
  EXPECT_EQ(std::count(not_run.err.begin(), not_run.err.end(), '\n'), 1) << not_run.err;
  write_test_run(dir + "/out", TestRun{});
  auto bad_port = run_longstream("view " + dir + "/out --port 70000", dir);
  EXPECT_EQ(bad_port.code, 2);
  EXPECT_NE(bad_port.err.find("port"), std::string::npos) << bad_port.err;
  // Without Debian's three.js the page cannot work: one line naming the package.
  ::setenv("LONGSTREAM_THREE_DIR", (dir + "/no-three").c_str(), 1);
  auto no_three = run_longstream("view " + dir + "/out --port 0", dir);
  ::unsetenv("LONGSTREAM_THREE_DIR");
  EXPECT_EQ(no_three.code, 1);
  EXPECT_NE(no_three.err.find("libjs-three"), std::string::npos) << no_three.err;
  EXPECT_EQ(std::count(no_three.err.begin(), no_three.err.end(), '\n'), 1) << no_three.err;
  // A port in use: one line, no crash.
  auto taken = serve(std::make_shared<viewer::RunFolderScene>(dir + "/out"));
  auto busy = run_longstream("view " + dir + "/out --port " + std::to_string(taken->port()), dir);
  EXPECT_EQ(busy.code, 1);
  EXPECT_NE(busy.err.find("cannot listen on 127.0.0.1:" + std::to_string(taken->port())), std::string::npos) << busy.err;
  // Another address than loopback is allowed, with a warning; Ctrl-C ends the viewer with 0.
  fs::create_directories(dir + "/any");
  CliProcess any("cli/longstream", {"view", dir + "/out", "--host", "0.0.0.0", "--port", "0"}, dir + "/any");
  for (int i = 0; i < 200 && any.err().find("serving") == std::string::npos; ++i) std::this_thread::sleep_for(50ms);
  EXPECT_NE(any.err().find("warning: the viewer listens on 0.0.0.0"), std::string::npos) << any.err();
  any.signal(SIGINT);
  EXPECT_EQ(any.wait(30s), 0) << any.err();
  // run --view: a bad port or --view-host alone are usage errors before any device work.
  ASSERT_EQ(run_longstream("example --output " + dir + "/frames --frames 2 --width 70 --height 56", dir).code, 0);
  const std::string run = "run --random-weights --config tiny --input " + dir + "/frames --size 70 --output " + dir;
  auto bad_view = run_longstream(run + "/r1 --view 99999", dir);
  EXPECT_EQ(bad_view.code, 2);
  EXPECT_NE(bad_view.err.find("viewer port"), std::string::npos) << bad_view.err;
  EXPECT_EQ(run_longstream(run + "/r2 --view-host 127.0.0.1", dir).code, 2);
}

}  // namespace
}  // namespace longstream::testing
