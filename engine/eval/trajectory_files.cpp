#include "engine/eval/trajectory_files.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <stdexcept>

#include "engine/pose/rotation.hpp"

namespace longstream::eval {

TrajectoryFormat parse_trajectory_format(const std::string& name) {
  if (name == "w2c") return TrajectoryFormat::W2C;
  if (name == "kitti") return TrajectoryFormat::Kitti;
  if (name == "tum") return TrajectoryFormat::Tum;
  throw std::invalid_argument("unknown trajectory format '" + name + "' (expected kitti, tum or w2c)");
}

namespace {

std::vector<double> parse_numbers(const std::string& line, const std::string& where) {
  std::vector<double> out;
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r' || *p == ',')) ++p;
    if (p >= end) break;
    if (*p == '+') ++p;  // from_chars does not take a leading '+'
    double v = 0;
    auto [next, ec] = std::from_chars(p, end, v);
    if (ec != std::errc() || (next < end && *next != ' ' && *next != '\t' && *next != '\r' && *next != ','))
      throw std::runtime_error(where + ": not a number: '" + line + "'");
    out.push_back(v);
    p = next;
  }
  return out;
}

PoseC2W from_w2c(const double* r, const double* t) {
  PoseC2W c;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c.R[3 * i + j] = r[3 * j + i];
  for (int i = 0; i < 3; ++i) c.position[i] = -(c.R[3 * i] * t[0] + c.R[3 * i + 1] * t[1] + c.R[3 * i + 2] * t[2]);
  return c;
}

// Calls `use(values, where)` for each data line (blank lines and '#' comments skipped)
// while it returns true; `where` is "path:line".
void for_each_data_line(const std::string& path,
                        const std::function<bool(const std::vector<double>&, const std::string&)>& use) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open trajectory file " + path);
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (!use(parse_numbers(line, where), where)) return;
  }
}

}  // namespace

TrajectoryFormat detect_trajectory_format(const std::string& path) {
  size_t count = 0;
  std::string where;
  for_each_data_line(path, [&](const std::vector<double>& v, const std::string& at) {
    count = v.size();
    where = at;
    return false;
  });
  if (where.empty()) throw std::runtime_error("trajectory file " + path + " has no poses");
  if (count == 8) return TrajectoryFormat::Tum;
  if (count == 12) return TrajectoryFormat::Kitti;
  if (count == 13) return TrajectoryFormat::W2C;
  throw std::runtime_error(where + ": cannot tell the trajectory format from " + std::to_string(count) +
                           " values (8: tum, 12: kitti, 13: w2c)");
}

std::vector<TrajectoryEntry> read_trajectory(const std::string& path, TrajectoryFormat format) {
  std::vector<TrajectoryEntry> out;
  int64_t row = 0;
  for_each_data_line(path, [&](const std::vector<double>& v, const std::string& where) {
    TrajectoryEntry e;
    e.index = row;
    e.timestamp = double(row);
    switch (format) {
      case TrajectoryFormat::W2C: {
        if (v.size() == 13) {
          // Also bounded (2^53: every integer exact), so the cast below is defined for inf/1e300.
          if (v[0] != std::floor(v[0]) || v[0] < 0 || v[0] > 9007199254740992.0)
            throw std::runtime_error(where + ": bad frame index");
          e.index = int64_t(v[0]);
          e.timestamp = v[0];
          e.c2w = from_w2c(&v[1], &v[10]);
          for (int k = 0; k < 9; ++k) e.w2c_R[size_t(k)] = v[size_t(1 + k)];
          e.w2c_t = {v[10], v[11], v[12]};
        } else if (v.size() == 12) {
          const double r[9] = {v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]};
          const double t[3] = {v[3], v[7], v[11]};
          e.c2w = from_w2c(r, t);
          for (int k = 0; k < 9; ++k) e.w2c_R[size_t(k)] = r[k];
          e.w2c_t = {t[0], t[1], t[2]};
        } else {
          throw std::runtime_error(where + ": expected 13 values (i, R row-major, t), got " +
                                   std::to_string(v.size()));
        }
        break;
      }
      case TrajectoryFormat::Kitti: {
        if (v.size() != 12)
          throw std::runtime_error(where + ": expected 12 values (KITTI [R | t]), got " + std::to_string(v.size()));
        e.c2w.R = {v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10]};
        e.c2w.position = {v[3], v[7], v[11]};
        break;
      }
      case TrajectoryFormat::Tum: {
        if (v.size() != 8)
          throw std::runtime_error(where + ": expected 8 values (t tx ty tz qx qy qz qw), got " +
                                   std::to_string(v.size()));
        const double n2 = v[4] * v[4] + v[5] * v[5] + v[6] * v[6] + v[7] * v[7];
        if (!(n2 > 0) || !std::isfinite(n2)) throw std::runtime_error(where + ": invalid quaternion");
        e.timestamp = v[0];
        e.c2w.position = {v[1], v[2], v[3]};
        e.c2w.R = pose::quat_to_mat(pose::QuatT<double>{v[4], v[5], v[6], v[7]});
        break;
      }
    }
    for (double x : v)
      if (!std::isfinite(x)) throw std::runtime_error(where + ": non-finite value");
    out.push_back(e);
    ++row;
    return true;
  });
  return out;
}

}  // namespace longstream::eval
