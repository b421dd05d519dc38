#include "cli/dataset/dataset_split.hpp"

#include <charconv>
#include <stdexcept>

namespace longstream::cli {

namespace {

bool parse_size(const std::string& s, size_t& out) {
  if (s.empty() || s.size() > 9) return false;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && p == s.data() + s.size();
}

}  // namespace

Shard parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !parse_size(text.substr(0, slash), s.index) ||
      !parse_size(text.substr(slash + 1), s.count) || s.count == 0 || s.index >= s.count)
    throw std::invalid_argument("--shard takes i/n with 0 <= i < n (e.g. 0/4), not '" + text + "'");
  return s;
}

std::vector<size_t> shard_positions(size_t total, const Shard& s) {
  std::vector<size_t> out;
  for (size_t k = s.index; k < total; k += s.count) out.push_back(k);
  return out;
}

std::vector<int> parse_device_list(const std::string& text, size_t available) {
  std::vector<int> out;
  if (text == "all") {
    for (size_t i = 0; i < available; ++i) out.push_back(int(i));
    if (out.empty()) throw std::invalid_argument("--devices all: no Vulkan device found");
    return out;
  }
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = std::min(text.find(',', start), text.size());
    size_t v = 0;
    if (!parse_size(text.substr(start, comma - start), v))
      throw std::invalid_argument("--devices takes 'all' or device indices like 0,2 (see `longstream devices`), not '" +
                                  text + "'");
    if (v >= available)
      throw std::invalid_argument("--devices: there is no device " + std::to_string(v) + " (" +
                                  std::to_string(available) + " found; see `longstream devices`)");
    out.push_back(int(v));
    start = comma + 1;
  }
  return out;
}

}  // namespace longstream::cli
