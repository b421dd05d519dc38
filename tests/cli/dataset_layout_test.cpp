// The dataset layout readers and the shard / device splits (no device): sequence lists
// from data_roots.txt, the searches without one, GT file resolution, strict camera YAML.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "cli/dataset/camera_yaml.hpp"
#include "cli/dataset/dataset_layout.hpp"
#include "cli/dataset/dataset_split.hpp"
#include "cli/dataset/sequence_status.hpp"
#include "tests/support/golden.hpp"

namespace {

namespace fs = std::filesystem;
using namespace longstream::cli;
using longstream::testing::golden_path;

void touch_image(const fs::path& p) {
  fs::create_directories(p.parent_path());
  cv::imwrite(p.string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
}

TEST(DatasetLayout, GoldenDatasetAsTheOfficialLoaderSeesIt) {
  const std::string root = golden_path("eval_dataset/dataset");
  const auto seqs = list_dataset_sequences(root);
  ASSERT_EQ(seqs.size(), 2u);
  EXPECT_EQ(seqs[0].name, "seq_a");
  EXPECT_EQ(seqs[1].name, "seq_b");
  const auto a = sequence_frames(seqs[0], "", 1, 0);
  EXPECT_EQ(a.camera, "00");
  ASSERT_EQ(a.images.size(), 6u);
  EXPECT_EQ(a.keys[5], "000005");
  // seq_a: camera-level GT; seq_b: the scene-root fall-backs.
  EXPECT_EQ(gt_camera_files(seqs[0], "00")->extri, root + "/seq_a/cameras/00/extri.yml");
  EXPECT_EQ(*gt_depth_root(seqs[0], "00"), root + "/seq_a/depths/00");
  const auto b = sequence_frames(seqs[1], "", 2, 3);  // [::2][:3] of 8
  EXPECT_EQ(b.camera, "01");
  EXPECT_EQ(b.keys, (std::vector<std::string>{"00000", "00002", "00004"}));
  EXPECT_EQ(gt_camera_files(seqs[1], "01")->extri, root + "/seq_b/extri.yml");
  EXPECT_EQ(*gt_depth_file(*gt_depth_root(seqs[1], "01"), b.image_dir, b.images[1]), root + "/seq_b/depths/00002.exr");
  EXPECT_EQ(sky_mask_file("pred/seq_a", a.image_dir, a.images[0]), "pred/seq_a/sky_masks/00__000000.png");
  const auto cams = read_gt_cameras(root + "/seq_b/extri.yml", root + "/seq_b/intri.yml");
  ASSERT_EQ(cams.size(), 8u);
  EXPECT_DOUBLE_EQ((*cams.at("00000").K)[0], 152.3);
  EXPECT_DOUBLE_EQ((*cams.at("00000").K)[4], 154.1276);
}

TEST(DatasetLayout, ListsWithoutADataRootsFile) {
  const std::string dir = longstream::testing::temp_dir("dataset_layout_search");
  // Nested official sequences (found by the images/ search) ...
  touch_image(dir + "/nested/town/a/images/00/0.png");
  touch_image(dir + "/nested/town/b/images/0.png");
  auto s = list_dataset_sequences(dir + "/nested");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[0].name, "a");
  EXPECT_EQ(s[1].root, dir + "/nested/town/b");
  // ... a plain folder of image folders, and a meta root that is one sequence.
  touch_image(dir + "/plain/x/0.png");
  touch_image(dir + "/plain/y/0.jpg");
  fs::create_directories(dir + "/plain/empty");
  s = list_dataset_sequences(dir + "/plain");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].name, "y");
  EXPECT_EQ(list_dataset_sequences(dir + "/nested/town/a").size(), 1u);
  // More than ten camera folders of one image each: one frame per folder, keyed by the
  // folder's name since the stems repeat.
  for (int i = 0; i < 11; ++i) touch_image(dir + "/frames/s/images/f" + std::to_string(10 + i) + "/image.png");
  const auto nested = sequence_frames(list_dataset_sequences(dir + "/frames/s")[0], "", 1, 0);
  ASSERT_EQ(nested.images.size(), 11u);
  EXPECT_EQ(nested.camera, "");
  EXPECT_EQ(nested.keys[0], "f10");
  EXPECT_EQ(nested.keys[10], "f20");
  // An explicit list wins; comments and blank lines are skipped; a missing entry is an error.
  std::ofstream(dir + "/plain/data_roots.txt") << "# test\n\ny\n";
  s = list_dataset_sequences(dir + "/plain");
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].name, "y");
  std::ofstream(dir + "/plain/mine.txt") << "x\nz\n";
  try {
    list_dataset_sequences(dir + "/plain", "mine.txt");
    FAIL() << "a listed sequence that does not exist must be an error";
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("mine.txt:2: sequence 'z'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(list_dataset_sequences(dir + "/plain/empty"), DatasetError);
  EXPECT_THROW(list_dataset_sequences(dir + "/nowhere"), DatasetError);
}

TEST(DatasetLayout, CameraYamlIsStrict) {
  const std::string dir = longstream::testing::temp_dir("dataset_layout_yaml");
  const std::string good = "%YAML:1.0\n---\nnames:\n  - \"a\"\nRot_a: !!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n"
                           "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\nT_a: !!opencv-matrix\n  rows: 3\n  cols: 1\n  dt: d\n"
                           "  data: [1, 2, 3]\n";
  std::ofstream(dir + "/good.yml") << good;
  const auto cams = read_gt_cameras(dir + "/good.yml", dir + "/no_intri.yml");
  ASSERT_EQ(cams.size(), 1u);
  EXPECT_EQ(cams.at("a").t[2], 3.0);
  EXPECT_FALSE(cams.at("a").K);
  auto expect_error = [&](const std::string& text, const std::string& needle) {
    std::ofstream(dir + "/bad.yml") << text;
    try {
      read_gt_cameras(dir + "/bad.yml", "");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const DatasetError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("%YAML:1.0\n---\nnames:\n  - 000000\n", "quoted string");  // an unquoted name
  expect_error(good.substr(0, good.find("T_a")), "no T_a");
  expect_error("%YAML:1.0\n---\nnames: [\"a\"]\nRot_a: !!opencv-matrix\n  rows: 2\n  cols: 2\n  dt: d\n  data: [1, 0, 0, 1]\n",
               "Rot_a must be 3x3");
  expect_error("not: [yaml", "bad.yml");
}

TEST(DatasetSplit, ShardsPartitionTheListRoundRobin) {
  EXPECT_EQ(shard_positions(7, parse_shard("0/3")), (std::vector<size_t>{0, 3, 6}));
  EXPECT_EQ(shard_positions(7, parse_shard("2/3")), (std::vector<size_t>{2, 5}));
  EXPECT_TRUE(shard_positions(2, parse_shard("2/3")).empty());
  for (const char* bad : {"3/3", "1", "a/2", "1/0", "-1/2", "1/2/3", ""})
    EXPECT_THROW(parse_shard(bad), std::invalid_argument) << bad;
  EXPECT_EQ(parse_device_list("all", 2), (std::vector<int>{0, 1}));
  EXPECT_EQ(parse_device_list("0,0", 1), (std::vector<int>{0, 0}));
  EXPECT_THROW(parse_device_list("1", 1), std::invalid_argument);
  EXPECT_THROW(parse_device_list("0,", 2), std::invalid_argument);
  EXPECT_THROW(parse_device_list("all", 0), std::invalid_argument);
}

TEST(DatasetResume, CompleteOnlyWithAFinishedSummary) {
  const std::string dir = longstream::testing::temp_dir("dataset_resume");
  auto with_summary = [&](const std::string& text) {
    std::ofstream(dir + "/summary.json", std::ios::trunc) << text;
    return run_output_complete(dir);
  };
  EXPECT_FALSE(run_output_complete(dir));  // nothing written yet
  EXPECT_TRUE(with_summary(R"({"frames": 3})"));
  EXPECT_TRUE(with_summary(R"({"frames": 3, "interrupted": false, "stop_reason": "end of input"})"));
  EXPECT_TRUE(with_summary(R"({"frames": 3, "stop_reason": "max frames"})"));
  EXPECT_FALSE(with_summary(R"({"frames": 3, "interrupted": true})"));
  EXPECT_FALSE(with_summary(R"({"frames": 3, "stop_reason": "source error: frame 2"})"));
  EXPECT_FALSE(with_summary(R"({"frames": 3, "dev)"));  // cut short
  EXPECT_FALSE(with_summary(R"({"device": "x"})"));
}

}  // namespace
