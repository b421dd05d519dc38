// cli/frame_source on generated image folders and a generated MJPG video.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <thread>

#include "io/sources/frame_source.hpp"
#include "io/sources/image_decode.hpp"
#include "tests/cli/frame_source_test_files.hpp"
#include "tests/support/golden.hpp"

namespace longstream::cli {
namespace {

namespace fs = std::filesystem;
using namespace test_files;

std::vector<io::Frame> read_all(io::FrameSource& s) {
  std::vector<io::Frame> frames;
  while (auto f = s.next()) frames.push_back(std::move(*f));
  return frames;
}

std::vector<std::string> names(const std::vector<io::Frame>& frames) {
  std::vector<std::string> out;
  for (const auto& f : frames) out.push_back(f.name);
  return out;
}

template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const io::FrameSourceError& e) {
    return e.what();
  }
  return "(no error)";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(FrameSource, ImagesAreSortedByNameAndPreprocessed) {
  const std::string dir = testing::temp_dir("frames");
  const char* files[] = {"b.png", "10.png", "a.png", "2.png", "B.png"};
  for (int i = 0; i < 5; ++i) write_image(dir + "/" + files[i], tagged_image(64, 48, 10 * (i + 1)));
  write_image(dir + "/.hidden.png", tagged_image(64, 48, 99));  // Python's glob skips dot files
  write_bytes(dir + "/notes.txt", "not an image");
  fs::create_directory(dir + "/sub.png");  // a folder is not an image

  auto source = io::open_image_folder(dir, {});
  EXPECT_EQ(source->frame_count(), 5u);
  const auto frames = read_all(*source);
  // Code point order, as Python's sorted(): digits, upper case, lower case.
  EXPECT_EQ(names(frames), (std::vector<std::string>{"10", "2", "B", "a", "b"}));
  const int tags[] = {20, 40, 50, 30, 10};
  for (size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE(frames[i].name);
    EXPECT_EQ(frames[i].index, i);
    EXPECT_EQ(frames[i].source_index, i);
    EXPECT_EQ(frames[i].timestamp, double(i));
    EXPECT_EQ(frames[i].source_width, 64);
    EXPECT_EQ(frames[i].source_height, 48);
    // 64x48 -> 518x388 (BICUBIC) -> 518x378.
    EXPECT_EQ(frames[i].rgb.width, 518);
    EXPECT_EQ(frames[i].rgb.height, 378);
    EXPECT_EQ(tag_of(frames[i].rgb), tags[i]);
    EXPECT_EQ(frames[i].chw.size(), 3u * 518 * 378);
    EXPECT_EQ(frames[i].chw, preprocess::to_model_input_chw(frames[i].rgb));
    EXPECT_EQ(frames[i].rgb, preprocess::official_resize(io::decode_image_file(frames[i].source)));
  }
  EXPECT_FALSE(source->next());  // stays at the end
}

TEST(FrameSource, StrideThenMaxFrames) {
  const std::string dir = testing::temp_dir("frames");
  for (int i = 0; i < 7; ++i) write_image(dir + "/f" + std::to_string(i) + ".png", tagged_image(32, 24, i));
  io::FrameSourceOptions o;
  o.stride = 2;
  o.max_frames = 3;
  auto source = io::open_image_folder(dir, o);
  EXPECT_EQ(source->frame_count(), 3u);
  const auto frames = read_all(*source);
  EXPECT_EQ(names(frames), (std::vector<std::string>{"f0", "f2", "f4"}));
  for (size_t i = 0; i < frames.size(); ++i) {
    EXPECT_EQ(frames[i].index, i);
    EXPECT_EQ(frames[i].source_index, 2 * i);
    EXPECT_EQ(frames[i].timestamp, double(2 * i));
  }
  o.max_frames = 0;
  o.stride = 3;
  EXPECT_EQ(names(read_all(*io::open_image_folder(dir, o))), (std::vector<std::string>{"f0", "f3", "f6"}));
  o.stride = 0;
  EXPECT_THROW(io::open_image_folder(dir, o), io::FrameSourceError);
}

TEST(FrameSource, PngBeatsJpgBeatsJpeg) {
  const std::string dir = testing::temp_dir("frames");
  write_image(dir + "/a.jpg", tagged_image(32, 24, 1));
  write_image(dir + "/b.jpeg", tagged_image(32, 24, 2));
  write_image(dir + "/c.png", tagged_image(32, 24, 3));
  EXPECT_EQ(io::list_image_files(dir), (std::vector<std::string>{dir + "/c.png"}));
  fs::remove(dir + "/c.png");
  EXPECT_EQ(io::list_image_files(dir), (std::vector<std::string>{dir + "/a.jpg"}));
  fs::remove(dir + "/a.jpg");
  EXPECT_EQ(io::list_image_files(dir), (std::vector<std::string>{dir + "/b.jpeg"}));
  // Only when no lower-case extension matches: any letter case (the official loader
  // would find nothing).
  fs::remove(dir + "/b.jpeg");
  write_image(dir + "/Z.JPG", tagged_image(32, 24, 4));
  write_image(dir + "/y.Png", tagged_image(32, 24, 5));
  EXPECT_EQ(io::list_image_files(dir), (std::vector<std::string>{dir + "/y.Png"}));
}

TEST(FrameSource, NestedFramesTakeTheFirstImageOfEachSubfolder) {
  const std::string dir = testing::temp_dir("frames");
  for (const char* sub : {"t1", "t0", "t2"}) {
    fs::create_directory(dir + "/" + sub);
    write_image(dir + "/" + sub + "/x.png", tagged_image(32, 24, 1));
    write_image(dir + "/" + sub + "/w.png", tagged_image(32, 24, 1));
  }
  EXPECT_EQ(io::list_image_files(dir),
            (std::vector<std::string>{dir + "/t0/w.png", dir + "/t1/w.png", dir + "/t2/w.png"}));
}

TEST(FrameSource, GeneralizableLayoutPicksTheFirstCameraOrTheNamedOne) {
  const std::string scene = testing::temp_dir("frames");
  fs::create_directories(scene + "/images/cam_b");
  fs::create_directories(scene + "/images/cam_a");
  for (int i = 0; i < 3; ++i) {
    write_image(scene + "/images/cam_a/" + std::to_string(i) + ".png", tagged_image(32, 24, 100 + i));
    write_image(scene + "/images/cam_b/" + std::to_string(i) + ".png", tagged_image(32, 24, 200 + i));
  }
  EXPECT_EQ(io::resolve_image_dir(scene), scene + "/images/cam_a");
  auto first = read_all(*io::open_image_folder(scene, {}));
  ASSERT_EQ(first.size(), 3u);
  EXPECT_EQ(tag_of(first[0].rgb), 100);
  io::FrameSourceOptions o;
  o.camera = "cam_b";
  auto named = read_all(*io::open_image_folder(scene, o));
  ASSERT_EQ(named.size(), 3u);
  EXPECT_EQ(tag_of(named[2].rgb), 202);
  o.camera = "cam_c";
  const std::string msg = error_of([&] { io::open_image_folder(scene, o); });
  EXPECT_TRUE(contains(msg, "cam_c") && contains(msg, "cam_a, cam_b")) << msg;
  // Images directly in images/ win over camera folders (official rule).
  write_image(scene + "/images/direct.png", tagged_image(32, 24, 7));
  EXPECT_EQ(io::resolve_image_dir(scene), scene + "/images");
  // A camera named for a plain folder is an error, not silently ignored.
  o.camera = "cam_a";
  EXPECT_TRUE(contains(error_of([&] { io::open_image_folder(scene + "/images/cam_a", o); }), "images/<camera>"));
}

TEST(FrameSource, MixedSizesStopWithBothSizesAndTheFile) {
  const std::string dir = testing::temp_dir("frames");
  write_image(dir + "/a.png", tagged_image(64, 48, 1));    // -> 518x378
  write_image(dir + "/b.png", tagged_image(128, 96, 2));   // same final size: fine
  write_image(dir + "/c.png", tagged_image(1241, 376, 3)); // -> 518x154
  auto source = io::open_image_folder(dir, {});
  ASSERT_TRUE(source->next());
  ASSERT_TRUE(source->next());
  const std::string msg = error_of([&] { source->next(); });
  EXPECT_TRUE(contains(msg, dir + "/c.png")) << msg;
  EXPECT_TRUE(contains(msg, "518x154")) << msg;
  EXPECT_TRUE(contains(msg, "518x378")) << msg;
  EXPECT_TRUE(contains(msg, "'a'")) << msg;
}

TEST(FrameSource, EmptyOrImagelessFoldersAreErrors) {
  const std::string dir = testing::temp_dir("frames");
  EXPECT_TRUE(contains(error_of([&] { io::open_image_folder(dir, {}); }), "empty")) << error_of([&] { io::open_image_folder(dir, {}); });
  write_bytes(dir + "/readme.txt", "x");
  EXPECT_TRUE(contains(error_of([&] { io::open_image_folder(dir, {}); }), "no images"));
  EXPECT_TRUE(contains(error_of([&] { io::open_frame_source(dir + "/nope", {}); }), "no such file"));
  EXPECT_TRUE(contains(error_of([&] { io::open_image_folder(dir + "/readme.txt", {}); }), "not a folder"));
}

TEST(FrameSource, CorruptFrameStopsTheSequenceNamingTheFile) {
  const std::string dir = testing::temp_dir("frames");
  write_image(dir + "/0.png", tagged_image(64, 48, 1));
  write_bytes(dir + "/1.png", "\x89PNG\r\n\x1a\n broken");
  write_image(dir + "/2.png", tagged_image(64, 48, 3));
  for (bool prefetch : {false, true}) {
    SCOPED_TRACE(prefetch ? "prefetching" : "direct");
    auto source = io::open_image_folder(dir, {});
    if (prefetch) source = io::prefetching(std::move(source));
    ASSERT_TRUE(source->next());
    const std::string msg = error_of([&] { source->next(); });
    EXPECT_TRUE(contains(msg, dir + "/1.png")) << msg;
  }
}

TEST(FrameSource, TooSmallImageIsAnErrorNamingTheFile) {
  const std::string dir = testing::temp_dir("frames");
  write_image(dir + "/thin.png", tagged_image(400, 5, 1));  // 518 x 6: no patch row
  auto source = io::open_image_folder(dir, {});
  const std::string msg = error_of([&] { source->next(); });
  EXPECT_TRUE(contains(msg, "thin.png") && contains(msg, "too small")) << msg;
}

TEST(FrameSource, SingleImageFileIsAOneFrameSequence) {
  const std::string dir = testing::temp_dir("frames");
  write_image(dir + "/one.jpg", tagged_image(64, 48, 1));
  auto frames = read_all(*io::open_frame_source(dir + "/one.jpg", {}));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(frames[0].name, "one");
}

TEST(FrameSource, VideoFramesTimestampsStrideAndMaxFrames) {
  const std::string dir = testing::temp_dir("frames");
  const std::string video = dir + "/clip.avi";
  write_video(video, 10, 10.0);
  auto source = io::open_frame_source(video, {});
  EXPECT_EQ(source->frame_count(), 10u);
  const auto frames = read_all(*source);
  ASSERT_EQ(frames.size(), 10u);
  for (size_t i = 0; i < frames.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(frames[i].index, i);
    EXPECT_EQ(frames[i].source_index, i);
    EXPECT_NEAR(frames[i].timestamp, 0.1 * double(i), 1e-6);
    EXPECT_EQ(frames[i].source, video);
    EXPECT_EQ(frames[i].source_width, 96);
    EXPECT_EQ(frames[i].source_height, 64);
    // 96x64 -> 518x345 (BICUBIC) -> 518x336.
    EXPECT_EQ(frames[i].rgb.width, 518);
    EXPECT_EQ(frames[i].rgb.height, 336);
    EXPECT_NEAR(tag_of(frames[i].rgb), 20 * int(i), 3);  // MJPG is lossy
  }
  EXPECT_EQ(frames[3].name, "frame_000003");

  // The same pixels as decoding the video directly and preprocessing the frame.
  cv::VideoCapture cap(video);
  cv::Mat bgr;
  ASSERT_TRUE(cap.read(bgr));
  EXPECT_EQ(frames[0].rgb, preprocess::official_resize(io::rgb_from_mat(bgr, "frame 0")));

  io::FrameSourceOptions o;
  o.stride = 3;
  o.max_frames = 3;
  auto strided = io::open_frame_source(video, o);
  EXPECT_EQ(strided->frame_count(), 3u);
  const auto some = read_all(*strided);
  EXPECT_EQ(names(some), (std::vector<std::string>{"frame_000000", "frame_000003", "frame_000006"}));
  ASSERT_EQ(some.size(), 3u);
  EXPECT_NEAR(some[2].timestamp, 0.6, 1e-6);
  EXPECT_NEAR(tag_of(some[2].rgb), 120, 3);
  o.max_frames = 0;
  EXPECT_EQ(read_all(*io::open_frame_source(video, o)).size(), 4u);  // 0, 3, 6, 9
}

TEST(FrameSource, UnreadableVideoIsAnError) {
  const std::string dir = testing::temp_dir("frames");
  write_bytes(dir + "/bad.avi", "RIFF not really a video");
  const std::string msg = error_of([&] { read_all(*io::open_frame_source(dir + "/bad.avi", {})); });
  EXPECT_TRUE(contains(msg, dir + "/bad.avi")) << msg;
  EXPECT_TRUE(contains(error_of([&] { io::open_video(dir, {}); }), "folder"));
}

// A source of synthetic frames that records how far production runs ahead of use.
class CountingSource final : public io::FrameSource {
 public:
  CountingSource(size_t n, std::atomic<size_t>& produced) : n_(n), produced_(produced) {}
  std::optional<io::Frame> next() override {
    if (i_ >= n_) return std::nullopt;
    io::Frame f;
    f.index = i_++;
    f.rgb = preprocess::RgbImage(14, 14);
    produced_.fetch_add(1);
    return f;
  }
  std::optional<size_t> frame_count() const override { return n_; }
  std::string description() const override { return "counting"; }

 private:
  size_t n_, i_ = 0;
  std::atomic<size_t>& produced_;
};

TEST(FrameSource, PrefetchingKeepsOrderAndABoundedQueue) {
  std::atomic<size_t> produced{0};
  auto source = io::prefetching(std::make_unique<CountingSource>(20, produced), 2);
  EXPECT_EQ(source->frame_count(), 20u);
  EXPECT_EQ(source->description(), "counting");
  size_t consumed = 0, max_ahead = 0;
  while (auto f = source->next()) {
    EXPECT_EQ(f->index, consumed);
    ++consumed;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));  // the "device" works
    max_ahead = std::max(max_ahead, produced.load() - consumed);
  }
  EXPECT_EQ(consumed, 20u);
  // Two queued frames plus at most the one being produced.
  EXPECT_LE(max_ahead, 3u);
  EXPECT_GE(max_ahead, 1u);  // it did work ahead
  EXPECT_FALSE(source->next());
}

TEST(FrameSource, PrefetchingMatchesDirectReadingAndStopsEarlyCleanly) {
  const std::string dir = testing::temp_dir("frames");
  for (int i = 0; i < 5; ++i) write_image(dir + "/" + std::to_string(i) + ".png", tagged_image(80, 60, 30 * i));
  const auto direct = read_all(*io::open_image_folder(dir, {}));
  const auto fetched = read_all(*io::prefetching(io::open_image_folder(dir, {})));
  ASSERT_EQ(direct.size(), fetched.size());
  for (size_t i = 0; i < direct.size(); ++i) {
    EXPECT_EQ(direct[i].name, fetched[i].name);
    EXPECT_EQ(direct[i].rgb, fetched[i].rgb);
    EXPECT_EQ(direct[i].chw, fetched[i].chw);
  }
  // Destroying it mid-sequence joins the worker without hanging.
  auto early = io::prefetching(io::open_image_folder(dir, {}));
  ASSERT_TRUE(early->next());
  early.reset();
}

}  // namespace
}  // namespace longstream::cli
