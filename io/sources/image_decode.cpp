#include "io/sources/image_decode.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <vector>

namespace longstream::io {

namespace {

bool is_jpeg(const std::vector<uint8_t>& b) { return b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF; }

// A baseline or progressive JPEG is complete when an EOI marker (FF D9) follows the
// first start-of-scan. Marker segments before the scan are skipped by their lengths, so
// an EXIF thumbnail's own EOI is not mistaken for the image's; inside entropy-coded data
// FF is always followed by 00 or a restart marker, so FF D9 there is the real end.
bool jpeg_is_complete(const std::vector<uint8_t>& b) {
  size_t i = 2;
  while (i + 1 < b.size()) {
    if (b[i] != 0xFF) return false;  // not at a marker: malformed header
    while (i < b.size() && b[i] == 0xFF) ++i;  // fill bytes
    if (i >= b.size()) return false;
    const uint8_t marker = b[i++];
    if (marker == 0xD9) return false;  // EOI before any scan
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    if (i + 1 >= b.size()) return false;
    const size_t length = (size_t(b[i]) << 8) | b[i + 1];
    if (length < 2) return false;
    i += length;
    if (marker == 0xDA) break;  // start of scan: entropy-coded data follows
  }
  for (; i + 1 < b.size(); ++i)
    if (b[i] == 0xFF && b[i + 1] == 0xD9) return true;
  return false;
}

uint8_t high_byte(uint16_t v) { return static_cast<uint8_t>(v >> 8); }
uint8_t clamp_to_byte(uint16_t v) { return static_cast<uint8_t>(std::min<uint16_t>(v, 255)); }

template <typename T, typename ToByte>
preprocess::RgbImage convert(const cv::Mat& m, ToByte to_byte) {
  preprocess::RgbImage out(m.cols, m.rows);
  const int channels = m.channels();
  for (int y = 0; y < m.rows; ++y) {
    const T* src = m.ptr<T>(y);
    uint8_t* dst = out.row(y);
    for (int x = 0; x < m.cols; ++x, src += channels, dst += 3) {
      if (channels == 1) {
        dst[0] = dst[1] = dst[2] = to_byte(src[0]);
      } else {  // BGR or BGRA: reorder, drop alpha
        dst[0] = to_byte(src[2]);
        dst[1] = to_byte(src[1]);
        dst[2] = to_byte(src[0]);
      }
    }
  }
  return out;
}

}  // namespace

preprocess::RgbImage rgb_from_mat(const cv::Mat& m, const std::string& label) {
  if (m.empty()) throw ImageDecodeError(label + ": empty image");
  const int channels = m.channels();
  if (channels != 1 && channels != 3 && channels != 4)
    throw ImageDecodeError(label + ": unsupported image with " + std::to_string(channels) + " channels");
  switch (m.depth()) {
    case CV_8U:
      return convert<uint8_t>(m, [](uint8_t v) { return v; });
    case CV_16U:
      return channels == 1 ? convert<uint16_t>(m, clamp_to_byte) : convert<uint16_t>(m, high_byte);
    default:
      throw ImageDecodeError(label + ": unsupported sample type (only 8- and 16-bit images are read)");
  }
}

preprocess::RgbImage decode_image_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw ImageDecodeError(path + ": no such file");
  if (std::filesystem::is_directory(path, ec)) throw ImageDecodeError(path + ": is a directory, not an image");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ImageDecodeError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw ImageDecodeError(path + ": read error");
  if (bytes.empty()) throw ImageDecodeError(path + ": empty file");
  if (is_jpeg(bytes) && !jpeg_is_complete(bytes))
    throw ImageDecodeError(path + ": truncated or corrupt JPEG (no end-of-image marker after the scan data)");
  cv::Mat mat;
  try {
    // ANYCOLOR keeps grey images single-channel (and strips alpha), ANYDEPTH keeps 16-bit
    // samples so the Pillow rules can be applied; neither disables EXIF orientation.
    mat = cv::imdecode(bytes, cv::IMREAD_ANYCOLOR | cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception& e) {
    throw ImageDecodeError(path + ": cannot decode image (" + e.err + ")");
  }
  if (mat.empty()) throw ImageDecodeError(path + ": cannot decode image (corrupt file or unsupported format)");
  return rgb_from_mat(mat, path);
}

}  // namespace longstream::io
