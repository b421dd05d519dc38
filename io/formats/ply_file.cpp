#include "io/formats/ply_file.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/formats/atomic_file.hpp"

namespace longstream::io {

void write_ply(const std::string& path, std::span<const float> xyz, std::span<const uint8_t> rgb) {
  if (xyz.size() % 3 != 0) throw std::invalid_argument("ply: xyz size is not a multiple of 3 (" + path + ")");
  const size_t n = xyz.size() / 3;
  const bool colour = !rgb.empty();
  if (colour && rgb.size() != xyz.size())
    throw std::invalid_argument("ply: " + std::to_string(rgb.size() / 3) + " colours for " + std::to_string(n) +
                                " points (" + path + ")");
  AtomicFile out(path);
  std::string header = "ply\nformat binary_little_endian 1.0\nelement vertex " + std::to_string(n) +
                       "\nproperty float x\nproperty float y\nproperty float z\n";
  if (colour) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  header += "end_header\n";
  out.write(header);
  const bool scale_up = colour && *std::max_element(rgb.begin(), rgb.end()) <= 1;
  const size_t record = colour ? 15 : 12;
  std::vector<char> buf;
  constexpr size_t kChunk = 65536;
  for (size_t start = 0; start < n; start += kChunk) {
    const size_t end = std::min(n, start + kChunk);
    buf.resize((end - start) * record);
    char* p = buf.data();
    for (size_t i = start; i < end; ++i) {
      std::memcpy(p, &xyz[3 * i], 12);
      p += 12;
      if (colour) {
        for (int c = 0; c < 3; ++c) *p++ = char(scale_up ? uint8_t(rgb[3 * i + c] * 255) : rgb[3 * i + c]);
      }
    }
    out.write(buf.data(), buf.size());
  }
  out.commit();
}

PlyCloud read_ply(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string line;
  if (!std::getline(in, line) || line != "ply") throw std::runtime_error(path + ": not a PLY file");
  struct Prop {
    std::string type, name;
  };
  std::vector<Prop> props;
  size_t count = 0;
  bool in_vertex = false, format_ok = false, have_vertex = false;
  while (true) {
    if (!std::getline(in, line)) throw std::runtime_error(path + ": PLY header without end_header");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line == "end_header") break;
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      std::string fmt;
      ls >> fmt;
      format_ok = fmt == "binary_little_endian";
    } else if (word == "element") {
      std::string name;
      long long n = -1;
      ls >> name >> n;
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (n < 0) throw std::runtime_error(path + ": bad vertex count");
        count = size_t(n);
        have_vertex = true;
      } else if (!have_vertex && n != 0) {
        // Data of elements declared before the vertices would come first.
        throw std::runtime_error(path + ": PLY elements before the vertices are not supported");
      }
    } else if (word == "property" && in_vertex) {
      Prop p;
      ls >> p.type >> p.name;
      if (p.type == "list") throw std::runtime_error(path + ": list properties are not supported");
      props.push_back(p);
    }
  }
  if (!format_ok) throw std::runtime_error(path + ": only binary_little_endian PLY is supported");
  auto type_size = [&](const std::string& t) -> size_t {
    if (t == "float" || t == "float32" || t == "int" || t == "uint" || t == "int32" || t == "uint32") return 4;
    if (t == "double" || t == "float64") return 8;
    if (t == "uchar" || t == "uint8" || t == "char" || t == "int8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    throw std::runtime_error(path + ": unsupported PLY property type " + t);
  };
  size_t record = 0;
  std::vector<size_t> offsets;
  int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1;
  for (size_t i = 0; i < props.size(); ++i) {
    offsets.push_back(record);
    record += type_size(props[i].type);
    const auto& nm = props[i].name;
    if (nm == "x") ix = int(i);
    if (nm == "y") iy = int(i);
    if (nm == "z") iz = int(i);
    if (nm == "red") ir = int(i);
    if (nm == "green") ig = int(i);
    if (nm == "blue") ib = int(i);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw std::runtime_error(path + ": PLY vertices have no x, y, z");
  const bool colour = ir >= 0 && ig >= 0 && ib >= 0;
  for (int c : {ix, iy, iz}) {
    const auto& t = props[size_t(c)].type;
    if (type_size(t) == 1 || t.find("int") != std::string::npos || t == "short" || t == "ushort")
      throw std::runtime_error(path + ": PLY coordinates must be float or double");
  }
  if (colour)
    for (int c : {ir, ig, ib})
      if (type_size(props[size_t(c)].type) != 1) throw std::runtime_error(path + ": PLY colours must be uchar");
  // A header must not make us allocate more than the file holds: check the vertex count
  // against the bytes after the header first (same message as the read loop below).
  const std::streampos data_start = in.tellg();
  in.seekg(0, std::ios::end);
  const uint64_t available = uint64_t(std::streamoff(in.tellg() - data_start));
  in.seekg(data_start);
  if (count > available / record)
    throw std::runtime_error(path + ": PLY data ends after " + std::to_string(available / record) + " of " +
                             std::to_string(count) + " vertices");
  PlyCloud cloud;
  cloud.xyz.resize(count * 3);
  if (colour) cloud.rgb.resize(count * 3);
  std::vector<char> rec(record);
  for (size_t v = 0; v < count; ++v) {
    if (!in.read(rec.data(), std::streamsize(record)))
      throw std::runtime_error(path + ": PLY data ends after " + std::to_string(v) + " of " +
                               std::to_string(count) + " vertices");
    const int axes[3] = {ix, iy, iz};
    for (int k = 0; k < 3; ++k) {
      const size_t off = offsets[size_t(axes[k])];
      if (type_size(props[size_t(axes[k])].type) == 4) {
        float f;
        std::memcpy(&f, rec.data() + off, 4);
        cloud.xyz[3 * v + k] = f;
      } else {
        double d;
        std::memcpy(&d, rec.data() + off, 8);
        cloud.xyz[3 * v + k] = float(d);
      }
    }
    if (colour) {
      const int cols[3] = {ir, ig, ib};
      for (int k = 0; k < 3; ++k) cloud.rgb[3 * v + k] = uint8_t(rec[offsets[size_t(cols[k])]]);
    }
  }
  return cloud;
}

}  // namespace longstream::io
