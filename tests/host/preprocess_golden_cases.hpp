#pragma once
// Reading ../shared/golden/preprocess.safetensors (README section 12): the per-image
// `cases` metadata and the stored U8 [H, W, 3] images. Header-only so the CLI tests,
// which decode the original files, share it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "engine/preprocess/rgb_image.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {

inline constexpr const char* kPreprocessGolden = "preprocess.safetensors";

struct PreprocessCase {
  std::string name;
  std::string file;  // relative to the golden folder
  std::string mode;  // Pillow mode of the file: RGB, L, RGBA
  std::optional<int> exif_orientation;
  int stored_w = 0, stored_h = 0;
  int oriented_w = 0, oriented_h = 0;
  int long_w = 0, long_h = 0;
  std::string long_filter;  // LANCZOS / BICUBIC
  int final_w = 0, final_h = 0;
};

inline std::vector<PreprocessCase> preprocess_cases() {
  const auto& file = golden_file(kPreprocessGolden);
  const auto it = file.metadata().find("cases");
  if (it == file.metadata().end()) throw std::runtime_error("preprocess.safetensors has no `cases` metadata");
  const auto json = nlohmann::json::parse(it->second);
  std::vector<PreprocessCase> cases;
  for (const auto& [name, c] : json.items()) {
    PreprocessCase pc;
    pc.name = name;
    pc.file = c.at("file").get<std::string>();
    pc.mode = c.at("mode").get<std::string>();
    if (!c.at("exif_orientation").is_null()) pc.exif_orientation = c.at("exif_orientation").get<int>();
    pc.stored_w = c.at("stored_size_wh")[0];
    pc.stored_h = c.at("stored_size_wh")[1];
    pc.oriented_w = c.at("oriented_size_wh")[0];
    pc.oriented_h = c.at("oriented_size_wh")[1];
    pc.long_w = c.at("long_side_size_wh")[0];
    pc.long_h = c.at("long_side_size_wh")[1];
    pc.long_filter = c.at("long_side_filter").get<std::string>();
    pc.final_w = c.at("final_size_wh")[0];
    pc.final_h = c.at("final_size_wh")[1];
    cases.push_back(pc);
  }
  return cases;
}

// A stored U8 [H, W, 3] tensor as an RgbImage.
inline preprocess::RgbImage golden_rgb(const std::string& tensor) {
  const auto& view = golden_file(kPreprocessGolden).tensor(tensor);
  if (view.dtype != weights::DType::U8 || view.shape.size() != 3 || view.shape[2] != 3)
    throw std::runtime_error(tensor + " is not U8 [H, W, 3]");
  preprocess::RgbImage img(static_cast<int>(view.shape[1]), static_cast<int>(view.shape[0]));
  std::memcpy(img.pixels.data(), view.data, img.pixels.size());
  return img;
}

// Number of differing bytes and the largest absolute difference between two images.
struct ImageDiff {
  size_t differing = 0;
  int max_abs = 0;
  double mean_abs = 0;
};

inline ImageDiff image_diff(const preprocess::RgbImage& a, const preprocess::RgbImage& b) {
  ImageDiff d;
  if (a.width != b.width || a.height != b.height) {
    ADD_FAILURE() << "size " << a.width << "x" << a.height << " vs " << b.width << "x" << b.height;
    d.differing = SIZE_MAX;
    d.max_abs = 255;
    return d;
  }
  double sum = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const int diff = std::abs(int(a.pixels[i]) - int(b.pixels[i]));
    if (diff) ++d.differing;
    d.max_abs = std::max(d.max_abs, diff);
    sum += diff;
  }
  d.mean_abs = a.pixels.empty() ? 0 : sum / double(a.pixels.size());
  return d;
}

}  // namespace longstream::testing
