#pragma once
// --masks DIR: one mask image per frame; 0 = drop the pixel from every point output
// (and zero its depth, as the official sky masking does), anything else = keep. This is
// the official sky_masks/ convention (mask > 0 kept) and COLMAP's (black ignored).
//
// The mask of an image `<parent>/<stem>.<ext>` is the first file that exists of
//   DIR/<stem>.png, DIR/<stem>.<ext>, DIR/<stem>.<ext>.png, DIR/<stem>.jpg,
//   DIR/<parent>__<stem>.png, DIR/<parent>__<stem>.<ext>, DIR/<parent>__<stem>.<ext>.png
// (the last three: the official sky_masks/ naming). A missing mask is an error naming the
// frame and the names tried, never a silent skip. Sizes: the original image's (resized
// to the model input with nearest neighbour, as the official code resizes its sky mask)
// or the model input's (used as is); any other size is an error.
#include <cstdint>
#include <string>
#include <vector>

namespace longstream::io {

class FrameMasks {
 public:
  // Throws std::runtime_error if `dir` is not a folder.
  explicit FrameMasks(std::string dir);
  // The keep mask (model_width * model_height values, 1 = keep) for the frame read from
  // `source_path` (for videos: the frame name, e.g. frame_000012, with no parent).
  std::vector<uint8_t> load(const std::string& source_path, int source_width, int source_height, int model_width,
                            int model_height) const;
  // The mask file load() would read, or "" (then `tried` lists the candidates).
  std::string find(const std::string& source_path, std::vector<std::string>* tried = nullptr) const;

 private:
  std::string dir_;
};

// Nearest-neighbour resize of a mask as OpenCV's INTER_NEAREST: source pixel
// floor(x * in / out) per axis. Returns 0/1.
std::vector<uint8_t> resize_mask_nearest(const std::vector<uint8_t>& mask, int width, int height, int out_width,
                                         int out_height);

}  // namespace longstream::io
