// `longstream eval --dataset` on bad datasets: each bad sequence is one clear error line,
// the others are evaluated and written, the exit status says so, and an earlier
// evaluation is not overwritten unasked.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace {

namespace fs = std::filesystem;
using longstream::testing::golden_path;
using longstream::testing::read_text;
using longstream::testing::run_longstream;

TEST(EvalDatasetErrors, BadSequencesAreReportedAndTheRestEvaluated) {
  const std::string dir = longstream::testing::temp_dir("eval_dataset_errors");
  const std::string golden = golden_path("eval_dataset");
  fs::copy(golden + "/dataset", dir + "/dataset", fs::copy_options::recursive);
  fs::copy(golden + "/predictions", dir + "/pred", fs::copy_options::recursive);
  // seq_b: an unreadable GT depth. seq_c: a copy of seq_a whose extri.yml has unquoted
  // names. seq_d: images only (no GT at all). seq_e: no predictions.
  std::ofstream(dir + "/dataset/seq_b/depths/00003.exr", std::ios::trunc) << "garbage";
  fs::copy(dir + "/dataset/seq_a", dir + "/dataset/seq_c", fs::copy_options::recursive);
  fs::copy(dir + "/pred/seq_a", dir + "/pred/seq_c", fs::copy_options::recursive);
  {
    std::string yml = read_text(dir + "/dataset/seq_c/cameras/00/extri.yml");
    for (size_t p; (p = yml.find("\"0000")) != std::string::npos;) yml.erase(p, 1), yml.erase(yml.find('"', p), 1);
    std::ofstream(dir + "/dataset/seq_c/cameras/00/extri.yml", std::ios::trunc) << yml;
  }
  fs::create_directories(dir + "/dataset/seq_d");
  fs::copy(dir + "/dataset/seq_a/images", dir + "/dataset/seq_d/images", fs::copy_options::recursive);
  fs::create_directories(dir + "/pred/seq_d");
  fs::copy(dir + "/dataset/seq_a", dir + "/dataset/seq_e", fs::copy_options::recursive);
  std::ofstream(dir + "/dataset/data_roots.txt", std::ios::trunc) << "seq_a\nseq_b\nseq_c\nseq_d\nseq_e\n";

  const std::string cmd = "eval --dataset " + dir + "/dataset --pred " + dir + "/pred --size 126";
  auto r = run_longstream(cmd, dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("seq_b: error: " + dir + "/dataset/seq_b/depths/00003.exr: cannot read ground-truth depth"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("seq_c: error: " + dir + "/dataset/seq_c/cameras/00/extri.yml: every entry of 'names' must "
                       "be a quoted string"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("seq_e: error: no predictions: " + dir + "/pred/seq_e is not a folder"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("2 of 5 sequences evaluated"), std::string::npos) << r.err;

  // seq_a is evaluated as official; seq_d has no ground truth (the official "skipped").
  const auto a = nlohmann::json::parse(read_text(dir + "/pred/metrics/seq_a.json"));
  const auto official = nlohmann::json::parse(read_text(golden + "/official/default/metrics/seq_a.json"));
  EXPECT_NEAR(a["pose"]["ate_rmse"].get<double>(), official["pose"]["ate_rmse"].get<double>(), 1e-12);
  EXPECT_EQ(a["video_dpt"]["num_valid_pixels"], official["video_dpt"]["num_valid_pixels"]);
  const auto d = nlohmann::json::parse(read_text(dir + "/pred/metrics/seq_d.json"));
  EXPECT_EQ(d["skipped"], "missing_gt");
  EXPECT_EQ(d["has_gt"], false);
  EXPECT_FALSE(fs::exists(dir + "/pred/metrics/seq_b.json"));
  const std::string summary_text = read_text(dir + "/pred/summary.json");
  const auto summary = nlohmann::json::parse(summary_text);
  EXPECT_EQ(summary["num_sequences"], 2);
  EXPECT_EQ(summary["num_sequences_with_gt"], 1);
  ASSERT_EQ(summary["failed_sequences"].size(), 3u);
  EXPECT_EQ(summary["failed_sequences"][0]["sequence"], "seq_b");
  EXPECT_EQ(summary["ate_rmse_mean"], a["pose"]["ate_rmse"]);

  // A second evaluation into the same folder is refused without --overwrite.
  r = run_longstream(cmd, dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("already holds an evaluation"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(read_text(dir + "/pred/summary.json"), summary_text);

  // Bad options: exit 2.
  for (const char* bad : {" --size 224", " --eval-max-points 0", " --point-f1-threshold -1", " --stride 0"}) {
    r = run_longstream(cmd + " --output " + dir + "/other" + bad, dir);
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.err;
  }
  r = run_longstream("eval --dataset " + dir + "/nowhere --pred " + dir + "/pred --output " + dir + "/o2", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("nowhere: not a folder"), std::string::npos) << r.err;
}

}  // namespace
