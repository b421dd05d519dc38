// `longstream eval --dataset` end to end against what the unmodified official eval.py wrote
// for ../shared/golden/eval_dataset under its four option sets (that folder's README,
// section 2). Tolerance: counts, booleans, strings and key order exact; continuous values
// within 1e-9 relative. Every official step is float64 except named float32 casts, the
// closest depth ratio / NN distance to a threshold is >= 3e-8 away (README section 5), so
// only summation order and the 3x3 SVD separate us from NumPy/SciPy (2.9e-13 seen).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/param_names.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::ordered_json;
using longstream::testing::golden_path;

ordered_json read_json(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return ordered_json::parse(in);
}

// Compares an official JSON value with ours; `pred_root` replaces the official
// "predictions" prefix of recorded paths.
void expect_same(const ordered_json& ours, const ordered_json& official, const std::string& where,
                 const std::string& pred_root) {
  ASSERT_EQ(ours.type(), official.type()) << where << ": " << ours.dump() << " vs " << official.dump();
  if (official.is_object()) {
    std::vector<std::string> ok, ek;
    for (auto it = ours.begin(); it != ours.end(); ++it) ok.push_back(it.key());
    for (auto it = official.begin(); it != official.end(); ++it) ek.push_back(it.key());
    ASSERT_EQ(ok, ek) << where << ": keys (in order)";
    for (auto it = official.begin(); it != official.end(); ++it)
      expect_same(ours[it.key()], it.value(), where + "." + it.key(), pred_root);
  } else if (official.is_array()) {
    ASSERT_EQ(ours.size(), official.size()) << where;
    for (size_t i = 0; i < official.size(); ++i)
      expect_same(ours[i], official[i], where + "[" + std::to_string(i) + "]", pred_root);
  } else if (official.is_number_float()) {
    const double a = ours.get<double>(), e = official.get<double>();
    EXPECT_LE(std::fabs(a - e), 1e-9 * std::fabs(e)) << where << ": " << a << " vs " << e;
  } else if (official.is_string()) {
    std::string e = official.get<std::string>();
    if (e.rfind("predictions/", 0) == 0) e = pred_root + e.substr(std::string("predictions").size());
    EXPECT_EQ(ours.get<std::string>(), e) << where;
  } else {
    EXPECT_EQ(ours, official) << where;
  }
}

struct OfficialRun {
  const char* name;
  const char* flags;
};

class EvalDatasetGolden : public ::testing::TestWithParam<OfficialRun> {};

TEST_P(EvalDatasetGolden, EqualsOfficialEvalPy) {
  const OfficialRun run = GetParam();
  const std::string dir = longstream::testing::temp_dir(std::string("eval_dataset_") + run.name);
  const std::string golden = golden_path("eval_dataset/official/" + std::string(run.name) + "/summary.json");
  const std::string root = golden_path("eval_dataset");
  const std::string out = dir + "/out";
  const auto r = longstream::testing::run_longstream("eval --dataset " + root + "/dataset --pred " + root +
                                                         "/predictions --output " + out + " --size 126 " + run.flags,
                                                     dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string pred_root = root + "/predictions";
  for (const char* seq : {"seq_a", "seq_b"}) {
    const std::string official = root + "/official/" + run.name + "/metrics/" + seq + ".json";
    // The plot goes to --output; the official one to the output root it also read from.
    ordered_json ours = read_json(out + "/metrics/" + seq + ".json");
    EXPECT_EQ(ours["pose"]["traj_3d_plot"], out + "/plots/" + seq + "_traj_3d.png");
    EXPECT_TRUE(fs::is_regular_file(out + "/plots/" + seq + "_traj_3d.png"));
    ours["pose"]["traj_3d_plot"] = pred_root + "/plots/" + seq + "_traj_3d.png";
    expect_same(ours, read_json(official), seq, pred_root);
  }
  ordered_json summary = read_json(out + "/summary.json");
  for (auto& s : summary["sequences"])
    s["pose"]["traj_3d_plot"] = pred_root + "/plots/" + s["sequence"].get<std::string>() + "_traj_3d.png";
  expect_same(summary, read_json(golden), "summary", pred_root);
}

INSTANTIATE_TEST_SUITE_P(
    Official, EvalDatasetGolden,
    ::testing::Values(OfficialRun{"default", ""},
                      OfficialRun{"se3_thresholds",
                                  "--no-align-scale --point-f1-threshold 0.1 --depth-rel-delta-threshold 1.1"},
                      OfficialRun{"voxel", "--eval-voxel-size 0.05"}, OfficialRun{"maxpts", "--eval-max-points 8000"}),
    [](const ::testing::TestParamInfo<OfficialRun>& info) { return std::string(info.param.name); });

// Written into the output root as official, the files are the official ones byte for byte
// where the values agree to the last digit: same keys, order, layout and float repr.
TEST(EvalDatasetGoldenBytes, SummaryLayoutIsPythonJsonDump) {
  const std::string dir = longstream::testing::temp_dir("eval_dataset_bytes");
  const std::string root = golden_path("eval_dataset");
  fs::copy(root + "/predictions", dir + "/predictions", fs::copy_options::recursive);
  fs::create_directory_symlink(root + "/dataset", dir + "/dataset");
  // Relative paths, as the official run recorded them: run from `dir`, with the official
  // option names (--img-path, --output-root).
  const std::string cmd = "cd " + dir + " && " + std::string(LONGSTREAM_BINARY_DIR) +
                          "/cli/longstream eval --img-path dataset --output-root predictions --size 126 --quiet > "
                          "out.txt 2> err.txt";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << longstream::testing::read_text(dir + "/err.txt");
  const std::string ours = longstream::testing::read_text(dir + "/predictions/metrics/seq_b.json");
  const std::string official = longstream::testing::read_text(root + "/official/default/metrics/seq_b.json");
  // Line by line: equal except lines whose floats differ in the last digits.
  std::istringstream a(ours), b(official);
  std::string la, lb;
  size_t lines = 0, differing = 0;
  while (std::getline(b, lb)) {
    ASSERT_TRUE(std::getline(a, la)) << "ours is shorter at line " << lines;
    ++lines;
    if (la != lb) {
      ++differing;
      // Only a number may differ: same text before the value.
      EXPECT_EQ(la.substr(0, la.find_first_of("-0123456789")), lb.substr(0, lb.find_first_of("-0123456789")));
    }
  }
  EXPECT_FALSE(std::getline(a, la)) << "ours is longer";
  EXPECT_GT(lines, 40u);
  EXPECT_LT(differing, lines / 2) << ours;
}

}  // namespace
