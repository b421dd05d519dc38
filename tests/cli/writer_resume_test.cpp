// SequenceWriter::save / resume (docs/outputs.md, "Resuming a run"): the golden frames
// written through a writer that is checkpointed, given more frames, dropped without
// finish() (as a kill leaves it), resumed from the checkpoint in a new writer and given
// the frames from the checkpoint on: every file equals an uninterrupted writer's byte for
// byte (both merged selections, the COLMAP export), the videos play with every frame, and
// nothing of the kill is left (.partial names, segments, spill files).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "io/writers/sequence_writer.hpp"
#include "tests/cli/golden_frame_results.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;


// Every regular file under `root`, by its path relative to it.
std::map<std::string, fs::path> files_under(const fs::path& root) {
  std::map<std::string, fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) files[fs::relative(e.path(), root).string()] = e.path();
  return files;
}

int video_frames(const fs::path& path) {
  cv::VideoCapture cap(path.string());
  if (!cap.isOpened()) return -1;
  int n = 0;
  for (cv::Mat m; cap.read(m);) ++n;
  return n;
}

const std::vector<io::FrameResult>& frames() {
  static const std::vector<io::FrameResult> f = [] {
    auto v = golden_frame_results();
    for (auto& r : v) {
      r.source_name = "scene/img_" + std::to_string(r.index) + ".png";
      r.source_width = 140;
      r.source_height = 112;
      r.known_intrinsics = pose::Intrinsics{60.0f + float(r.index), 61.0f, 35.0f, 28.0f};  // focal errors, intri_known.txt
    }
    return v;
  }();
  return f;
}

io::OutputOptions options(io::MergedSelection selection, const fs::path& colmap_dir) {
  io::OutputOptions o;
  o.max_frame_points = 1000;    // the per-frame subset
  o.max_merged_points = 10000;  // reached at frame 3 of 20 (3,920 pixels a frame)
  o.merged_selection = selection;
  io::ColmapExportOptions c;
  c.dir = colmap_dir.string();
  c.max_points = 8000;
  o.colmap = c;
  return o;
}

const nlohmann::json kSummary = {{"device", "test"}, {"frames_captured", 20}};

struct Case {
  io::MergedSelection selection;
  std::vector<size_t> checkpoints;  // frames written at each save(); the last one is resumed
};

void PrintTo(const Case& c, std::ostream* out) {
  *out << (c.selection == io::MergedSelection::Official ? "official" : "reservoir") << " selection, saved at";
  for (size_t k : c.checkpoints) *out << ' ' << k;
}

class WriterResume : public ::testing::TestWithParam<Case> {};

TEST_P(WriterResume, EveryFileEqualsAnUninterruptedWriters) {
  const Case& c = GetParam();
  const size_t n = frames().size(), k = c.checkpoints.back();
  const fs::path dir = temp_dir("writer_resume_" + std::to_string(int(c.selection)) + "_" + std::to_string(k));
  const fs::path whole = dir / "whole", resumed = dir / "resumed";
  {
    io::SequenceWriter w;
    w.open(whole.string(), options(c.selection, dir / "whole_colmap"));
    for (const auto& f : frames()) w.add_frame(f);
    w.finish(kSummary);
  }
  const io::OutputOptions o = options(c.selection, dir / "resumed_colmap");
  std::stringstream state;
  {
    io::SequenceWriter killed;
    killed.open(resumed.string(), o);
    for (size_t i = 0; i < k + 3; ++i) {
      for (size_t cp : c.checkpoints)
        if (i == cp) {
          state.str("");
          killed.save(state);
        }
      killed.add_frame(frames()[i]);
    }
  }  // dropped unfinished: no summary, no merged clouds, the videos not under their names
  EXPECT_FALSE(fs::exists(resumed / "summary.json"));
  EXPECT_FALSE(fs::exists(resumed / "images" / "rgb.mp4"));
  {
    io::SequenceWriter w;
    w.resume(resumed.string(), o, state);
    for (size_t i = k; i < n; ++i) w.add_frame(frames()[i]);
    w.finish(kSummary);
  }

  for (const auto& [a_root, b_root] : {std::pair{whole, resumed}, std::pair{dir / "whole_colmap", dir / "resumed_colmap"}}) {
    const auto a = files_under(a_root), b = files_under(b_root);
    std::vector<std::string> names_a, names_b;
    for (const auto& [name, _] : a) names_a.push_back(name);
    for (const auto& [name, _] : b) names_b.push_back(name);
    ASSERT_EQ(names_a, names_b) << "the same files in " << a_root << " and " << b_root;
    for (const auto& [name, path] : a) {
      if (path.extension() == ".mp4") {
        EXPECT_EQ(video_frames(path), int(n)) << name;
        EXPECT_EQ(video_frames(b.at(name)), int(n)) << name;
      } else if (name == "longstream_export.json" || name == "summary.json") {  // they name the other folder
        auto ja = nlohmann::json::parse(read_text(path)), jb = nlohmann::json::parse(read_text(b.at(name)));
        for (auto* j : {&ja, &jb}) {
          j->erase("run");
          if (j->contains("outputs")) (*j)["outputs"]["colmap"].erase("dir");
        }
        EXPECT_EQ(ja, jb) << name;
      } else {
        EXPECT_TRUE(read_text(path) == read_text(b.at(name))) << name << " differs";
      }
    }
  }
  const auto summary = nlohmann::json::parse(read_text(resumed / "summary.json"));
  EXPECT_EQ(summary["outputs"]["frames"], n);
  EXPECT_EQ(summary["outputs"]["point_head_full_points"], 10000);
  EXPECT_EQ(summary["intrinsics"]["focal_error_vs_given"]["frames"], n);
}

INSTANTIATE_TEST_SUITE_P(
    Checkpoints, WriterResume,
    ::testing::Values(Case{io::MergedSelection::Official, {2}}, Case{io::MergedSelection::Official, {5, 11}},
                      Case{io::MergedSelection::Reservoir, {2}}, Case{io::MergedSelection::Reservoir, {5, 11}}),
    [](const auto& info) {
      std::string name = info.param.selection == io::MergedSelection::Official ? "Official" : "Reservoir";
      for (size_t k : info.param.checkpoints) name += "_SavedAt" + std::to_string(k);
      return name;
    });

TEST(WriterResume, RefusesOtherOutputOptions) {
  const fs::path dir = temp_dir("writer_resume_options");
  io::OutputOptions o;
  std::stringstream state;
  {
    io::SequenceWriter w;
    w.open((dir / "out").string(), o);
    w.add_frame(frames()[0]);
    w.save(state);
  }
  o.save_videos = false;
  io::SequenceWriter w;
  try {
    w.resume((dir / "out").string(), o, state);
    FAIL() << "resumed with other options";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("other output options"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace longstream::testing
