// The writers' file discipline (docs/outputs.md, "No torn files"): whole files appear under
// their name only when complete, appended files keep whole lines across a failed write,
// and a failed write is one WriteFailed naming the file and the cause. Write failures
// come from RLIMIT_FSIZE (EFBIG, "File too large"), which needs no root and no mount;
// the full-disk run is tests/cli/run_disk_full_test.cpp.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/formats/append_file.hpp"
#include "io/formats/atomic_file.hpp"
#include "io/formats/file_write.hpp"
#include "io/formats/frame_times_file.hpp"
#include "io/formats/merged_point_cloud.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/results_stream.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/file_size_limit.hpp"
#include "tests/support/golden.hpp"

namespace longstream::io {
namespace {

namespace fs = std::filesystem;

using testing::FileSizeLimit;

TEST(IoAtomicFile, AppearsUnderItsNameOnlyWhenCommitted) {
  const std::string dir = testing::temp_dir("atomic_file");
  const std::string path = dir + "/a.bin";
  {
    AtomicFile f(path);
    f.write("head ");
    f.stream() << "tail " << 42;
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::exists(AtomicFile::partial_path(path)));
    f.commit();
  }
  EXPECT_EQ(testing::read_text(path), "head tail 42");
  EXPECT_FALSE(fs::exists(AtomicFile::partial_path(path)));
  {
    AtomicFile dropped(path);  // an exception before commit: the old file stays, no .partial
    dropped.write("new");
  }
  EXPECT_EQ(testing::read_text(path), "head tail 42");
  EXPECT_FALSE(fs::exists(AtomicFile::partial_path(path)));
}

TEST(IoAtomicFile, AFailedWriteNamesTheFileAndTheCauseAndLeavesNothing) {
  const std::string dir = testing::temp_dir("atomic_file_fail");
  const std::string path = dir + "/big.npy";
  const std::vector<float> values(100000, 1.0f);
  try {
    FileSizeLimit limit(4096);
    write_npy_f32(path, {int64_t(values.size())}, values);
    FAIL() << "no error";
  } catch (const WriteFailed& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + path + ": File too large");
    EXPECT_EQ(e.path(), path);
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(AtomicFile::partial_path(path)));
}

TEST(IoAtomicFile, AnUnwritableFolderIsAWriteFailed) {
  EXPECT_THROW(write_file_atomically("/proc/no_such_folder/x.json", "{}"), WriteFailed);
}

TEST(IoAppendFile, AFailedLineIsCutBackToTheLastWholeLine) {
  const std::string path = testing::temp_dir("append_file") + "/lines.txt";
  AppendFile f;
  f.open(path);
  f.append("# header\n");
  f.append("1 2 3\n");
  const std::string before = testing::read_text(path);
  {
    FileSizeLimit limit(before.size() + 10);  // the next line gets 10 of its 40 bytes out
    EXPECT_THROW(f.append(std::string(39, 'x') + "\n"), WriteFailed);
  }
  EXPECT_EQ(testing::read_text(path), before);
  EXPECT_EQ(f.size(), before.size());
  f.append("4 5 6\n");  // space again: appending goes on after the last whole line
  EXPECT_EQ(testing::read_text(path), before + "4 5 6\n");
  EXPECT_THROW(f.append("no newline"), std::logic_error);
}

TEST(IoAppendFile, ReopenCutsBackToACheckpointLength) {
  const std::string path = testing::temp_dir("append_reopen") + "/lines.txt";
  AppendFile f;
  f.open(path);
  f.append("a\n");
  const uint64_t checkpoint = f.size();
  f.append("b\n");
  f.close();
  AppendFile g;
  g.reopen(path, checkpoint);
  g.append("c\n");
  g.close();
  EXPECT_EQ(testing::read_text(path), "a\nc\n");
  AppendFile h;
  EXPECT_THROW(h.reopen(path, 100), std::runtime_error);  // shorter than recorded
}

TEST(IoFrameTimesFile, ResumedFromAStateEqualsOneUninterruptedFile) {
  const std::string dir = testing::temp_dir("frame_times_resume");
  auto line = [](FrameTimesFile& f, int i) { f.add(i, size_t(2 * i), 0.5 * i, 1765830000.25 + i, 12.5 + i); };
  FrameTimesFile whole;
  whole.open(dir + "/whole.txt");
  for (int i = 0; i < 6; ++i) line(whole, i);
  whole.close();

  std::stringstream state;
  {
    FrameTimesFile killed;
    killed.open(dir + "/resumed.txt");
    for (int i = 0; i < 3; ++i) line(killed, i);
    killed.save(state);
    for (int i = 3; i < 5; ++i) line(killed, i);  // lost with the kill, written again
  }
  FrameTimesFile resumed;
  resumed.restore(dir + "/resumed.txt", state);
  for (int i = 3; i < 6; ++i) line(resumed, i);
  resumed.close();
  EXPECT_EQ(testing::read_text(dir + "/resumed.txt"), testing::read_text(dir + "/whole.txt"));
}

TEST(IoResultsStream, ResumedFromAStateEqualsOneUninterruptedFile) {
  const std::string dir = testing::temp_dir("results_resume");
  auto line = [](ResultsStream& r, int i) { r.write({{"frame", i}, {"x", 0.25 * i}}); };
  ResultsStream whole;
  whole.open(dir + "/whole.jsonl", true);
  for (int i = 0; i < 6; ++i) line(whole, i);
  whole.close();

  std::stringstream state;
  {
    ResultsStream killed;
    killed.open(dir + "/resumed.jsonl", true);
    for (int i = 0; i < 2; ++i) line(killed, i);
    killed.save(state);
    for (int i = 2; i < 4; ++i) line(killed, i);
  }
  ResultsStream resumed;
  resumed.restore(dir + "/resumed.jsonl", state);
  EXPECT_EQ(resumed.lines(), 2u);
  for (int i = 2; i < 6; ++i) line(resumed, i);
  EXPECT_EQ(resumed.lines(), 6u);
  resumed.close();
  EXPECT_EQ(testing::read_text(dir + "/resumed.jsonl"), testing::read_text(dir + "/whole.jsonl"));
}

// Frames of a few hundred points each, some dropped (mask, confidence, non-finite).
struct CloudFrame {
  std::vector<float> xyz, conf;
  std::vector<uint8_t> rgb, keep;
};

std::vector<CloudFrame> cloud_frames(int count) {
  std::vector<CloudFrame> frames(count);
  for (int f = 0; f < count; ++f) {
    const int n = 300 + 17 * f;
    for (int i = 0; i < n; ++i) {
      frames[f].xyz.insert(frames[f].xyz.end(), {float(f), float(i), float(f * i % 7)});
      frames[f].rgb.insert(frames[f].rgb.end(), {uint8_t(f), uint8_t(i), uint8_t(3 * i)});
      frames[f].conf.push_back(i % 11 == 0 ? -1.0f : 1.0f);
      frames[f].keep.push_back(i % 13 == 0 ? 0 : 1);
    }
  }
  return frames;
}

class IoMergedPointCloudResume : public ::testing::TestWithParam<std::tuple<MergedSelection, int>> {};

// Saved at frame k (before the budget is reached for k = 2, after it for k = 9), points
// added after the save, dropped unfinished (a kill), restored into a new cloud, the frames
// from k on added again: the same files as one cloud fed straight through.
TEST_P(IoMergedPointCloudResume, EqualsAnUninterruptedCloud) {
  const auto [selection, k] = GetParam();
  const std::string dir = testing::temp_dir("merged_resume_" + std::to_string(int(selection)) + "_" + std::to_string(k));
  const auto frames = cloud_frames(14);
  const size_t budget = 2500;
  auto add = [&](MergedPointCloud& c, int f) { c.add(frames[f].xyz, frames[f].rgb, frames[f].conf, frames[f].keep, f); };
  {
    MergedPointCloud whole(budget, 0.0f, 1, dir + "/whole.spill", selection);
    for (int f = 0; f < 14; ++f) add(whole, f);
    whole.write(dir + "/whole");
  }
  std::stringstream state;
  {
    MergedPointCloud killed(budget, 0.0f, 1, dir + "/resumed.spill", selection);
    for (int f = 0; f < k; ++f) add(killed, f);
    killed.save(state);
    for (int f = k; f < k + 3; ++f) add(killed, f);
  }
  if (selection == MergedSelection::Official) {
    EXPECT_TRUE(fs::exists(dir + "/resumed.spill"));  // kept for the resume
  }
  MergedPointCloud resumed(budget, 0.0f, 1, dir + "/resumed.spill", selection);
  resumed.restore(state);
  for (int f = k; f < 14; ++f) add(resumed, f);
  resumed.write(dir + "/resumed");
  EXPECT_FALSE(fs::exists(dir + "/resumed.spill"));
  EXPECT_GT(resumed.offered(), budget);
  for (const char* ext : {".ply", ".npy"}) {
    const std::string a = testing::read_text(dir + "/whole" + ext), b = testing::read_text(dir + "/resumed" + ext);
    EXPECT_FALSE(a.empty()) << ext;
    EXPECT_TRUE(a == b) << ext << " differs";
  }
}

INSTANTIATE_TEST_SUITE_P(BothSelections, IoMergedPointCloudResume,
                         ::testing::Combine(::testing::Values(MergedSelection::Official, MergedSelection::Reservoir),
                                            ::testing::Values(2, 9)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param) == MergedSelection::Official ? "Official"
                                                                                                  : "Reservoir") +
                                  "SavedAtFrame" + std::to_string(std::get<1>(info.param));
                         });

TEST(IoMergedPointCloudResume, RefusesAStateOfAnotherSelection) {
  const std::string dir = testing::temp_dir("merged_resume_other");
  std::stringstream state;
  MergedPointCloud a(10, 0.0f, 0, dir + "/a.spill", MergedSelection::Reservoir);
  a.save(state);
  MergedPointCloud b(10, 0.0f, 0, dir + "/b.spill", MergedSelection::Official);
  EXPECT_THROW(b.restore(state), std::runtime_error);
}

}  // namespace
}  // namespace longstream::io
