#pragma once
// Two run folders with the same outputs: every file byte for byte, except what differs
// between any two runs (summary.json's timings and latency, and whether it was resumed;
// frame_times.txt's capture and latency columns) and the videos (re-encoded when joined
// after a resume: same frame count).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

namespace longstream::testing {

inline std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

namespace run_folder_compare_detail {
namespace fs = std::filesystem;

// summary.json without what differs between any two runs (timings) or says it was resumed.
inline nlohmann::json comparable_summary(const fs::path& p) {
  nlohmann::json j = nlohmann::json::parse(file_bytes(p));
  for (const char* key : {"timings", "latency_ms", "resumes"}) j.erase(key);
  return j;
}

// frame_times.txt without the capture time and latency columns.
inline std::string frame_columns(const fs::path& p) {
  std::istringstream in(file_bytes(p));
  std::string out;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ls(line);
    std::string a, b, c;
    ls >> a >> b >> c;
    out += a + " " + b + " " + c + "\n";
  }
  return out;
}

inline size_t video_frames(const fs::path& p) {
  cv::VideoCapture cap(p.string());
  size_t n = 0;
  for (cv::Mat m; cap.read(m);) ++n;
  return n;
}

}  // namespace run_folder_compare_detail

inline void expect_same_outputs(const std::filesystem::path& want, const std::filesystem::path& got, size_t frames) {
  namespace fs = std::filesystem;
  using namespace run_folder_compare_detail;
  std::vector<std::string> a, b;
  for (const auto& e : fs::recursive_directory_iterator(want))
    if (e.is_regular_file()) a.push_back(fs::relative(e.path(), want).string());
  for (const auto& e : fs::recursive_directory_iterator(got))
    if (e.is_regular_file()) b.push_back(fs::relative(e.path(), got).string());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  ASSERT_EQ(a, b) << "the two runs wrote other files";
  for (const auto& rel : a) {
    if (rel.ends_with("stdout.txt") || rel.ends_with("stderr.txt")) continue;
    if (rel == "summary.json") {
      EXPECT_EQ(comparable_summary(want / rel), comparable_summary(got / rel));
    } else if (rel.ends_with("frame_times.txt")) {
      EXPECT_EQ(frame_columns(want / rel), frame_columns(got / rel)) << rel;
    } else if (rel.ends_with(".mp4")) {
      EXPECT_EQ(video_frames(got / rel), frames) << rel;
    } else {
      EXPECT_TRUE(file_bytes(want / rel) == file_bytes(got / rel)) << rel << " differs";
    }
  }
}

}  // namespace longstream::testing
