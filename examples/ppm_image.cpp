#include "ppm_image.hpp"

#include <cctype>
#include <fstream>
#include <stdexcept>

namespace {

// The next header token, skipping whitespace and # comments.
std::string token(std::istream& in) {
  std::string t;
  char c;
  while (in.get(c)) {
    if (c == '#') {
      std::string comment;
      std::getline(in, comment);
    } else if (std::isspace(static_cast<unsigned char>(c))) {
      if (!t.empty()) return t;
    } else {
      t += c;
    }
  }
  return t;
}

int positive(const std::string& t, const std::string& path) {
  size_t used = 0;
  int v = 0;
  try {
    v = std::stoi(t, &used);
  } catch (const std::exception&) {
  }
  if (used != t.size() || v <= 0 || v > 65535) throw std::runtime_error(path + ": bad PPM header value '" + t + "'");
  return v;
}

}  // namespace

PpmImage read_ppm(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  if (token(in) != "P6") throw std::runtime_error(path + ": not a binary PPM (P6) file");
  PpmImage img;
  img.width = positive(token(in), path);
  img.height = positive(token(in), path);
  if (positive(token(in), path) != 255) throw std::runtime_error(path + ": only 8-bit PPM (maxval 255) is read");
  img.rgb.resize(size_t(img.width) * size_t(img.height) * 3);
  in.read(reinterpret_cast<char*>(img.rgb.data()), std::streamsize(img.rgb.size()));
  if (in.gcount() != std::streamsize(img.rgb.size())) throw std::runtime_error(path + ": truncated pixel data");
  return img;
}
