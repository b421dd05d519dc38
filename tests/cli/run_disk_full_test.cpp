// `longstream run` on a full disk and into a read-only folder (docs/outputs.md, "No torn
// files"): the run stops with exit code 4 and one line naming the file and the cause, and
// every file it left parses (PLY header and size, npy header and size, PNG decodes, JSON
// parses, text files end on a full line, videos play) or has a .partial name.
//
// The small file system is a 3 MB tmpfs the test mounts, which needs root: otherwise the
// test skips saying why. Under CI=true (which runs as root) a mount that fails is a failure.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "io/formats/npy_file.hpp"
#include "engine/stream/checkpoint_file.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/pattern_frames.hpp"
#include "tests/support/run_folder_compare.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

// A tmpfs of `size` mounted on `dir` while it lives.
class SmallFileSystem {
 public:
  SmallFileSystem(const std::string& dir, const std::string& size) : dir_(dir) {
    fs::create_directories(dir);
    mounted_ = std::system(("mount -t tmpfs -o size=" + size + " tmpfs " + dir + " 2>/dev/null").c_str()) == 0;
  }
  ~SmallFileSystem() {
    if (mounted_) (void)!std::system(("umount " + dir_).c_str());
  }
  bool mounted() const { return mounted_; }
  bool remount_read_only() const { return std::system(("mount -o remount,ro " + dir_).c_str()) == 0; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

bool in_ci() {
  const char* ci = std::getenv("CI");
  return ci && std::string(ci) == "true";
}

// Mounts the tmpfs or says why not: skip (not root, or a mount refused outside CI) or fail.
#define MOUNT_OR_SKIP(small)                                                                   \
  do {                                                                                         \
    if (!(small).mounted()) {                                                                  \
      if (geteuid() != 0) GTEST_SKIP() << "mounting the small tmpfs needs root";               \
      if (in_ci()) FAIL() << "CI=true runs as root, and mounting a tmpfs failed";              \
      GTEST_SKIP() << "mount -t tmpfs failed (a container without CAP_SYS_ADMIN?)";            \
    }                                                                                          \
  } while (0)

std::string run_args(const std::string& input, const std::string& out) {
  return "run --random-weights --config tiny --input " + input + " --output " + out +
         " --size 70 --mode streaming --keyframe-stride 4 --refresh 3 --quiet";
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  return lines;
}

// "element vertex N" and the records after end_header: exactly N of them.
void expect_whole_ply(const fs::path& path) {
  const std::string t = read_text(path.string());
  const size_t e = t.find("element vertex "), h = t.find("end_header\n");
  ASSERT_TRUE(t.rfind("ply\n", 0) == 0 && e != std::string::npos && h != std::string::npos) << path;
  const size_t n = std::stoull(t.substr(e + 15));
  const size_t record = t.find("property uchar red") != std::string::npos ? 15 : 12;
  EXPECT_EQ(t.size(), h + 11 + n * record) << path;
}

void expect_whole_npy(const fs::path& path) {
  const auto a = io::read_npy(path.string());  // throws on a bad header or short data
  size_t count = 1;
  for (int64_t d : a.shape) count *= size_t(d);
  const std::string t = read_text(path.string());
  const size_t header = 10 + (uint8_t(t[8]) | size_t(uint8_t(t[9])) << 8);
  EXPECT_EQ(t.size(), header + 4 * count) << path;
}

// Every file under `root` is whole, or has a .partial name; returns how many were checked.
size_t expect_every_file_whole(const fs::path& root) {
  size_t checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const fs::path& p = e.path();
    const std::string name = p.filename().string(), ext = p.extension().string();
    SCOPED_TRACE(p.string());
    if (name.find(".partial") != std::string::npos) continue;
    ++checked;
    if (ext == ".ply") {
      expect_whole_ply(p);
    } else if (ext == ".npy") {
      EXPECT_NO_THROW(expect_whole_npy(p));
    } else if (ext == ".png") {
      EXPECT_FALSE(cv::imread(p.string()).empty());
    } else if (ext == ".json") {
      EXPECT_FALSE(nlohmann::json::parse(read_text(p.string()), nullptr, false).is_discarded());
    } else if (ext == ".txt") {
      const std::string t = read_text(p.string());
      EXPECT_TRUE(!t.empty() && t.back() == '\n') << "ends on a full line";
    } else if (ext == ".mp4") {
      cv::VideoCapture cap(p.string());
      cv::Mat frame;
      EXPECT_TRUE(cap.isOpened() && cap.read(frame)) << "plays";
    } else if (name == "checkpoint.lsvk") {  // the last complete checkpoint: --resume continues there
      EXPECT_NO_THROW(stream::decode_checkpoint(read_text(p.string())));
    } else {
      ADD_FAILURE() << "a file the run should not leave";
    }
  }
  return checked;
}

struct DiskFullCase {
  const char* name;
  const char* options;   // more `run` options
  const char* fails_at;  // the file named, under OUT/ ("" = any)
};

void PrintTo(const DiskFullCase& c, std::ostream* out) { *out << c.name; }

class RunDiskFull : public ::testing::TestWithParam<DiskFullCase> {};

// With the per-frame files the disk fills at about frame 15 of 60 (~200 KB a frame);
// without them the 60 frames fit and the merged cloud (3.5 MB) does not, at the end.
TEST_P(RunDiskFull, StopsWithExitCode4AndOneLineAndLeavesEveryFileWhole) {
  const DiskFullCase& c = GetParam();
  const std::string dir = temp_dir("run_disk_full");
  write_frames(dir + "/frames", 60);
  SmallFileSystem small(dir + "/small", "3m");
  MOUNT_OR_SKIP(small);
  const std::string out = dir + "/small/out";
  const auto r = run_longstream(run_args(dir + "/frames", out) + " " + c.options, dir);
  EXPECT_EQ(r.code, 4) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0].rfind("longstream run: error: cannot write " + out + "/" + c.fails_at, 0), 0u) << lines[0];
  EXPECT_NE(lines[0].find(": No space left on device"), std::string::npos) << lines[0];
  EXPECT_GT(expect_every_file_whole(out), 5u);
  // The frames before the failure are there, on whole lines.
  const auto poses = lines_of(read_text(out + "/poses/abs_pose.txt"));
  EXPECT_GE(poses.size(), 3u);
  EXPECT_FALSE(fs::exists(out + "/summary.json"));  // the run did not finish
}

INSTANTIATE_TEST_SUITE_P(Outputs, RunDiskFull,
                         ::testing::Values(DiskFullCase{"FrameFiles", "", ""},
                                           // No checkpoint: one written by the 30 s rule on a slow
                                           // machine keeps the spill files for --resume and fills the
                                           // disk before the end (TheLastCheckpoint... covers that).
                                           DiskFullCase{"MergedCloudAtTheEnd", "--frame-files no --checkpoint-every 0",
                                                        "points/point_head_full.ply"}),
                         [](const auto& info) { return std::string(info.param.name); });

// The checkpoint written before the disk filled is resumable once there is room again, and
// the resumed run's outputs equal those of a run that never ran out of space.
TEST(RunDiskFull, TheLastCheckpointResumesOnceSpaceIsFreed) {
  const std::string dir = temp_dir("run_disk_full_resume");
  write_frames(dir + "/frames", 16);
  const std::string args = " --checkpoint-every 2 --no-frame-points --results ";
  auto whole = run_longstream(run_args(dir + "/frames", dir + "/whole") + args + dir + "/whole.jsonl", dir);
  ASSERT_EQ(whole.code, 0) << whole.err;
  // The run's outputs take 4.2 MB, its checkpoint up to 1.3 MB (twice while it is replaced):
  // 16 MB with a filler of 11 leaves room for about half the run.
  SmallFileSystem small(dir + "/small", "16m");
  MOUNT_OR_SKIP(small);
  const std::string filler = dir + "/small/filler";
  ASSERT_EQ(std::system(("head -c 11000000 /dev/zero > " + filler).c_str()), 0);
  const std::string out = dir + "/small/out";
  const auto full = run_longstream(run_args(dir + "/frames", out) + args + dir + "/small/out.jsonl", dir);
  ASSERT_EQ(full.code, 4) << full.err;
  EXPECT_NE(full.err.find(": No space left on device"), std::string::npos) << full.err;
  ASSERT_TRUE(fs::exists(out + "/checkpoint.lsvk"));
  EXPECT_EQ(file_bytes(out + "/checkpoint.lsvk").find("\"frames_done\":0,"), std::string::npos)
      << "the disk filled before the first checkpoint";
  fs::remove(filler);
  const auto resumed = run_longstream("run --resume " + out, dir);
  ASSERT_EQ(resumed.code, 0) << resumed.err;
  expect_same_outputs(dir + "/whole", out, 16);
}

TEST(RunReadOnly, AFolderThatCannotBeCreatedIsExitCode4NamingIt) {
  const std::string dir = temp_dir("run_read_only");
  write_frames(dir + "/frames", 2);
  SmallFileSystem small(dir + "/small", "1m");
  MOUNT_OR_SKIP(small);
  ASSERT_TRUE(small.remount_read_only());
  const std::string out = dir + "/small/out";
  const auto r = run_longstream(run_args(dir + "/frames", out), dir);
  EXPECT_EQ(r.code, 4) << r.err;
  const auto lines = lines_of(r.err);
  ASSERT_EQ(lines.size(), 1u) << r.err;
  EXPECT_EQ(lines[0], "longstream run: error: cannot write " + out + ": Read-only file system");
}

}  // namespace
}  // namespace longstream::testing
