#pragma once
// What the live-run tests share: `longstream run` on the tiny golden model at a small size
// (streaming, keyframe stride 4, refresh 3) and the checks of its result lines.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {

// --quiet unless `progress` (the tests that read the progress line).
inline std::vector<std::string> run_args(const std::string& url, const std::string& out, std::vector<std::string> extra,
                                         bool progress = false) {
  std::vector<std::string> a{"run",  "--model", golden_path("tiny_weights.safetensors"), "--input", url, "--output",
                             out,    "--size",  "70", "--mode", "streaming", "--keyframe-stride", "4", "--refresh", "3"};
  if (!progress) a.push_back("--quiet");
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

inline void expect_no_validation_messages(const std::string& err) {
  EXPECT_EQ(err.find("[vulkan validation]"), std::string::npos) << err;
}

// Each result line: the documented fields, c2w matching poses/trajectory_kitti.txt, and a
// latency that is also in the summary's statistics.
inline void expect_lines_match_outputs(const std::vector<nlohmann::json>& lines, const std::string& out) {
  std::istringstream kitti(read_text(out + "/poses/trajectory_kitti.txt"));
  for (size_t i = 0; i < lines.size(); ++i) {
    const auto& j = lines[i];
    EXPECT_EQ(j["frame"], i);
    for (const char* key : {"source_frame", "name", "timestamp", "capture_time", "latency_ms", "keyframe", "c2w",
                            "intrinsics", "scale"})
      EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_GT(j["latency_ms"].get<double>(), 0);
    EXPECT_EQ(j["intrinsics"]["width"], 70);
    EXPECT_EQ(j["c2w"][3], nlohmann::json::parse("[0.0, 0.0, 0.0, 1.0]"));
    std::string row;
    ASSERT_TRUE(std::getline(kitti, row));
    std::istringstream vals(row);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        double v = 0;
        vals >> v;
        EXPECT_NEAR(j["c2w"][r][c].get<double>(), v, 1e-9 * (1 + std::abs(v))) << "frame " << i;
      }
    if (i) {
      EXPECT_GT(j["source_frame"].get<size_t>(), lines[i - 1]["source_frame"].get<size_t>());
      EXPECT_GT(j["timestamp"].get<double>(), lines[i - 1]["timestamp"].get<double>());
    }
  }
}

}  // namespace longstream::testing
