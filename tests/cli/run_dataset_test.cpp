// `longstream run --dataset` end to end with the tiny golden model (lavapipe): the golden
// evaluation dataset reconstructed with two workers on device 0, resumed, evaluated by
// `eval --dataset`; a failing sequence reported while the others are kept; usage errors.
// Kept small for CI: 2 sequences x 3 frames at 70 px. Two runs sharing an OUT_ROOT by
// mistake (overlapping shards) run each sequence once (claim files); a stale claim is taken over.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/dataset/sequence_status.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace {

namespace fs = std::filesystem;
using longstream::testing::golden_path;
using longstream::testing::read_text;
using longstream::testing::run_longstream;

size_t count_rows(const std::string& path) {
  std::ifstream in(path);
  size_t n = 0;
  for (std::string line; std::getline(in, line);) n += !line.empty() && line[0] != '#';
  return n;
}

TEST(RunDataset, ReconstructsResumesAndEvaluatesADataset) {
  const std::string dir = longstream::testing::temp_dir("run_dataset");
  const std::string weights = golden_path("tiny_weights.safetensors");
  const std::string dataset = golden_path("eval_dataset/dataset");
  // seq_b is half-written by an earlier, interrupted run: redone, its leftovers replaced.
  fs::create_directories(dir + "/out/seq_b/poses");
  std::ofstream(dir + "/out/seq_b/poses/abs_pose.txt") << "# w2c\nleftover\n";
  const std::string cmd = "run --dataset " + dataset + " --output " + dir + "/out --model " + weights +
                          " --size 70 --max-frames 3 --no-videos --no-frame-points --devices 0,0";
  auto r = run_longstream(cmd, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* seq : {"seq_a", "seq_b"}) {
    const std::string out = dir + "/out/" + seq;
    EXPECT_EQ(count_rows(out + "/poses/abs_pose.txt"), 3u) << seq;
    EXPECT_EQ(nlohmann::json::parse(read_text(out + "/summary.json"))["frames"], 3) << seq;
    const std::string log = read_text(dir + "/out/logs/" + seq + ".log");
    EXPECT_NE(log.find("wrote 3 frames"), std::string::npos) << log;
    EXPECT_EQ(log.find("[vulkan validation]"), std::string::npos) << log;
  }
  EXPECT_NE(r.err.find("seq_b: done"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 of 2 sequences complete (2 run now, 0 already complete), 0 failed"), std::string::npos)
      << r.err;

  // Again: both complete, nothing rerun (the outputs keep their time stamps).
  const auto before = fs::last_write_time(dir + "/out/seq_a/summary.json");
  r = run_longstream(cmd, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("seq_a: complete, skipped"), std::string::npos) << r.err;
  EXPECT_EQ(fs::last_write_time(dir + "/out/seq_a/summary.json"), before);

  // The official evaluation of what was written: every metric present and sane.
  r = run_longstream("eval --dataset " + dataset + " --pred " + dir + "/out --size 70 --max-frames 3 --quiet", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto summary = nlohmann::json::parse(read_text(dir + "/out/summary.json"));
  EXPECT_EQ(summary["num_sequences"], 2);
  for (const auto& s : summary["sequences"]) {
    EXPECT_EQ(s["pose"]["num_pose_pairs"], 3) << s.dump();
    EXPECT_EQ(s["video_dpt"]["num_frames"], 3) << s.dump();
    EXPECT_GT(s["video_dpt"]["num_valid_pixels"].get<int>(), 1000) << s.dump();
    EXPECT_GT(s["pointcloud"]["point_head"]["num_gt_points"].get<int>(), 1000) << s.dump();
    EXPECT_GE(s["pointcloud"]["dpt_unproj"]["f1"].get<double>(), 0.0);
  }
  EXPECT_TRUE(summary["point_head_cd_mean"].is_number());
}

TEST(RunDataset, AFailingSequenceIsReportedAndTheOthersKept) {
  const std::string dir = longstream::testing::temp_dir("run_dataset_fail");
  // A complete sequence (from an earlier run), a corrupt one, and one without images.
  for (const char* s : {"done", "corrupt", "empty"}) fs::create_directories(dir + "/ds/" + s + "/images/00");
  cv::imwrite(dir + "/ds/done/images/00/0.png", cv::Mat(8, 8, CV_8UC3, cv::Scalar(9, 9, 9)));
  std::ofstream(dir + "/ds/corrupt/images/00/0.png") << "not a png";
  std::ofstream(dir + "/ds/data_roots.txt") << "done\ncorrupt\nempty\n";
  fs::create_directories(dir + "/out/done");
  std::ofstream(dir + "/out/done/summary.json") << "{\"frames\": 1}";
  std::ofstream(dir + "/out/done/mine.txt") << "keep";
  const std::string base = "run --dataset " + dir + "/ds --output " + dir + "/out --model " +
                           golden_path("tiny_weights.safetensors") + " --size 70";
  auto r = run_longstream(base, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("corrupt: FAILED (exit 1):"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("0.png"), std::string::npos) << r.err;  // the child's error names the file
  EXPECT_NE(r.err.find("empty: FAILED"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 of 3 sequences complete (0 run now, 1 already complete), 2 failed"), std::string::npos)
      << r.err;
  EXPECT_EQ(read_text(dir + "/out/done/mine.txt"), "keep");
  EXPECT_EQ(read_text(dir + "/out/done/summary.json"), "{\"frames\": 1}");

  // Shard 1/2 of [done, corrupt, empty] is [corrupt] alone; 0/2 is [done, empty].
  r = run_longstream(base + " --shard 1/2", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_EQ(r.err.find("done:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("1 sequences (shard 1/2 of 3)"), std::string::npos) << r.err;

  // Usage errors: exit 2 before any work.
  for (const std::string& bad : {base + " --shard 2/2", base + " --input x", base + " --devices 99",
                                 base + " --overwrite", base + " --claim-stale-after 0",
                                 base + " --claim-stale-after soon", "run --dataset " + dir + "/ds"}) {
    r = run_longstream(bad, dir);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.err;
  }
  // Options every child refuses stop the dataset after the first refusal.
  r = run_longstream(base + " --mode sideways", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("the run options were refused"), std::string::npos) << r.err;
}

TEST(RunDataset, AStopSignalReachesTheWorkers) {
  const std::string dir = longstream::testing::temp_dir("run_dataset_signal");
  // a has enough frames that it cannot finish before the signal lands, even when its log
  // fills only late (a loaded machine): 4 frames once raced the signal and completed.
  for (const auto& [s, frames] : {std::pair{"a", 40}, std::pair{"b", 4}}) {
    fs::create_directories(dir + "/ds/" + s);
    for (int i = 0; i < frames; ++i)
      cv::imwrite(dir + "/ds/" + s + "/" + std::to_string(i) + ".png", cv::Mat(56, 70, CV_8UC3, cv::Scalar(i, 50, 90)));
  }
  // SIGTERM once the first worker's log exists: the worker is stopped (killed, or stopped
  // cleanly after its frame in flight where `run` handles the signal), reported, and b never
  // starts; the parent exits only after its worker has, and a is not complete.
  const std::string cmd = "cd " + dir + " && bash -c '" + std::string(LONGSTREAM_BINARY_DIR) +
                          "/cli/longstream run --dataset ds --output out --model " +
                          golden_path("tiny_weights.safetensors") +
                          " --size 70 2> err.txt & p=$!; while [ ! -s out/logs/a.log ]; do sleep 0.05; done; "
                          "kill -TERM $p; wait $p; echo $? > rc.txt'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string err = read_text(dir + "/err.txt");
  EXPECT_EQ(read_text(dir + "/rc.txt"), "1\n") << err;
  EXPECT_TRUE(err.find("a: FAILED (killed by signal 15)") != std::string::npos ||
              err.find("a: FAILED (exit 143)") != std::string::npos)
      << err;
  EXPECT_NE(err.find("stopped by signal 15"), std::string::npos) << err;
  EXPECT_NE(err.find("1 not started"), std::string::npos) << err;
  EXPECT_FALSE(longstream::cli::run_output_complete(dir + "/out/a"));
  EXPECT_FALSE(fs::exists(dir + "/out/b"));
}

TEST(RunDataset, OverlappingShardsRunEachSequenceOnce) {
  const std::string dir = longstream::testing::temp_dir("run_dataset_overlap");
  // a is long enough to be under way when the second run starts.
  for (const auto& [s, frames] : {std::pair{"a", 8}, std::pair{"b", 3}, std::pair{"c", 3}, std::pair{"d", 3}}) {
    fs::create_directories(dir + "/ds/" + s);
    for (int i = 0; i < frames; ++i)
      cv::imwrite(dir + "/ds/" + s + "/" + std::to_string(i) + ".png", cv::Mat(56, 70, CV_8UC3, cv::Scalar(i, 50, 90)));
  }
  // d's claim was left by a run on this host killed with SIGKILL: stale, taken over at once.
  fs::create_directories(dir + "/out/logs");
  const pid_t gone = fork();
  if (gone == 0) _exit(0);
  waitpid(gone, nullptr, 0);
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  std::ofstream(dir + "/out/logs/d.claim") << "host=" << host << "\npid=" << gone << "\nsince=1797874371\n";
  // The whole dataset, and by mistake shard 0/2 (a, c) beside it on the same OUT_ROOT, started
  // once the first has claimed a: the second leaves a to the first, takes c (or finds it
  // complete), and waits for a; both end complete, and no sequence ran twice.
  const std::string run = std::string(LONGSTREAM_BINARY_DIR) + "/cli/longstream run --dataset ds --output out --model " +
                          golden_path("tiny_weights.safetensors") + " --size 70 --no-videos --no-frame-points";
  const std::string cmd = "cd " + dir + " && bash -c '" + run + " 2> all.txt & p=$!; " +
                          "while [ ! -s out/logs/a.claim ]; do sleep 0.05; done; " + run +
                          " --shard 0/2 2> shard.txt; echo $? > shard_rc.txt; wait $p; echo $? > all_rc.txt'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string all = read_text(dir + "/all.txt"), shard = read_text(dir + "/shard.txt");
  EXPECT_EQ(read_text(dir + "/all_rc.txt"), "0\n") << all;
  EXPECT_EQ(read_text(dir + "/shard_rc.txt"), "0\n") << shard;
  EXPECT_NE(shard.find("a: claimed by host "), std::string::npos) << shard;
  EXPECT_EQ(shard.find("a: started"), std::string::npos) << shard;
  for (const char* s : {"a", "b", "c", "d"}) {
    const std::string started = std::string(s) + ": started";
    size_t n = 0;
    for (const std::string* text : {&all, &shard})
      for (size_t at = text->find(started); at != std::string::npos; at = text->find(started, at + 1)) ++n;
    EXPECT_EQ(n, 1u) << s << "\n" << all << "\n" << shard;
    EXPECT_TRUE(longstream::cli::run_output_complete(dir + "/out/" + s)) << s;
    EXPECT_FALSE(fs::exists(dir + "/out/logs/" + s + ".claim")) << s;
  }
  EXPECT_NE(shard.find("2 of 2 sequences complete"), std::string::npos) << shard;
  EXPECT_NE(all.find("d: took over the stale claim of host " + std::string(host) + " pid " + std::to_string(gone)),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("on this host is gone"), std::string::npos) << all;
}

}  // namespace
