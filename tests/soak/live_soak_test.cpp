// The soak test (ctest label `slow`, built with -DLONGSTREAM_SLOW_TESTS=ON; not in the
// default suite): a live MJPEG source delivering 5,000 processed frames through three
// server drops and one kill -9 with --resume. Asserts every frame once in the results, every
// gap reported, and memory flat (resident set of the run: on lavapipe the device memory is
// host memory too, so it covers both; the flatness test's bound, 8 MiB, after warm-up).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "tests/support/cli_process.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/mjpeg_server.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

constexpr size_t kFrames = 5000;

size_t resident_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stoul(line.substr(6));
  return 0;
}

size_t result_lines(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty();
  return n;
}

// Waits until the results file holds `lines` lines (or the run ended); samples the RSS.
void run_until(CliProcess& run, const std::string& results, size_t lines, std::vector<size_t>& rss) {
  while (run.running() && result_lines(results) < lines) {
    rss.push_back(resident_kib(run.pid()));
    std::this_thread::sleep_for(500ms);
  }
}

// No growth, with the flatness test's bound: after the first tenth of the samples (the
// merged-cloud reservoirs fill), the median of the last tenth is within 8 MiB of the median
// of the second tenth. Medians, since each checkpoint write holds its bytes for a moment.
void expect_flat(const std::vector<size_t>& rss, const char* what) {
  ASSERT_GT(rss.size(), 40u) << what;
  auto median_of = [&](size_t begin, size_t end) {
    std::vector<size_t> part(rss.begin() + long(begin), rss.begin() + long(end));
    std::sort(part.begin(), part.end());
    return double(part[part.size() / 2]);
  };
  const size_t tenth = rss.size() / 10;
  const double early = median_of(tenth, 2 * tenth), late = median_of(rss.size() - tenth, rss.size());
  const auto [low, high] = std::minmax_element(rss.begin() + long(tenth), rss.end());
  std::cout << "soak, " << what << ": " << rss.size() << " RSS samples; median " << early / 1024 << " MiB early, "
            << late / 1024 << " MiB late; range " << double(*low) / 1024 << " .. " << double(*high) / 1024 << " MiB\n";
  EXPECT_LT(late, early + 8 * 1024) << what << ": resident memory grew by more than 8 MiB";
}

TEST(LiveSoak, FiveThousandFramesThroughThreeDropsAndAKill) {
  const std::string dir = temp_dir("live_soak");
  const std::string out = dir + "/out", results = dir + "/results.jsonl";
  auto server = std::make_unique<MjpegServer>(MjpegServerOptions{.fps = 60, .frames = 0});
  const int port = server->port();
  const std::vector<std::string> args{"run", "--model", golden_path("tiny_weights.safetensors"), "--input",
                                      server->url(), "--output", out, "--size", "70", "--mode", "streaming",
                                      "--max-frames", std::to_string(kFrames), "--results", results,
                                      "--checkpoint-every", "200", "--reconnect-after", "1", "--stall-timeout", "60",
                                      "--quiet"};
  std::vector<size_t> rss, rss_resumed;  // per process: the resumed one holds the same state anew
  auto drop = [&] {  // the server goes away for 3 s and comes back on the same port
    server.reset();
    std::this_thread::sleep_for(3s);
    server = std::make_unique<MjpegServer>(MjpegServerOptions{.fps = 60, .frames = 0, .port = port});
  };
  {
    CliProcess run("cli/longstream", args, dir);
    for (size_t at : {600, 1200}) {
      run_until(run, results, at, rss);
      drop();
    }
    run_until(run, results, 2500, rss);
    ASSERT_TRUE(run.running()) << run.err();
    run.signal(SIGKILL);
    EXPECT_EQ(run.wait(), 128 + SIGKILL);
  }
  ASSERT_TRUE(fs::exists(out + "/checkpoint.lsvk"));
  CliProcess resumed("cli/longstream", {"run", "--resume", out}, dir);
  run_until(resumed, results, 3800, rss_resumed);
  drop();
  run_until(resumed, results, kFrames, rss_resumed);
  ASSERT_EQ(resumed.wait(std::chrono::seconds(1800)), 0) << resumed.err();

  // Every frame once, in order (the lines written after the last checkpoint were cut back
  // and written again by the resumed run).
  std::ifstream in(results);
  std::set<int64_t> frames;
  size_t lines = 0, gaps_seen = 0;
  int64_t last = -1;
  for (std::string line; std::getline(in, line); ++lines) {
    const auto j = nlohmann::json::parse(line);
    const int64_t f = j["frame"].get<int64_t>();
    EXPECT_EQ(f, last + 1) << "line " << lines;
    last = f;
    frames.insert(f);
    gaps_seen += j.contains("gap_before_s");
  }
  EXPECT_EQ(lines, kFrames);
  EXPECT_EQ(frames.size(), kFrames);
  const auto summary = nlohmann::json::parse(read_text(out + "/summary.json"));
  EXPECT_EQ(summary["frames"], kFrames);
  EXPECT_EQ(summary["resumes"], 1);
  // Three drops and the kill: four gaps, each followed by frames, each on a result line.
  EXPECT_EQ(summary["gaps"].size(), 4u) << summary["gaps"].dump();
  EXPECT_EQ(summary["reconnects"], 4);
  EXPECT_EQ(gaps_seen, 4u);
  expect_flat(rss, "the first run");
  expect_flat(rss_resumed, "the resumed run");
}

}  // namespace
}  // namespace longstream::testing
