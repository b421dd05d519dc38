#include "engine/pose/calibration_file.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

namespace longstream::pose {
namespace {

constexpr double kMaxImageSide = 1e6;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_lines(std::string_view text) {
  std::vector<std::string_view> lines;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = text.find('\n', start);
    const size_t stop = end == std::string_view::npos ? text.size() : end;
    std::string_view line = text.substr(start, stop - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return lines;
}

// One finite number, the whole of `s`.
std::optional<double> number(std::string_view s) {
  s = trim(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return std::nullopt;
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

// Numbers separated by commas and/or blanks.
std::vector<double> numbers(std::string_view s, const std::string& where) {
  std::vector<double> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == ',' || s[i] == '\r' || s[i] == '\n')) ++i;
    if (i >= s.size()) break;
    size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t' && s[j] != ',' && s[j] != '\r' && s[j] != '\n') ++j;
    const auto v = number(s.substr(i, j - i));
    if (!v) throw CalibrationError(where + ": '" + std::string(s.substr(i, j - i)) + "' is not a finite number");
    out.push_back(*v);
    i = j;
  }
  return out;
}

// A value that must also be a finite float (the engine's intrinsics are float32).
float to_float(double v, const std::string& where) {
  if (!(std::fabs(v) <= double(std::numeric_limits<float>::max())))
    throw CalibrationError(where + ": " + std::to_string(v) + " is out of range");
  return float(v);
}

int image_side(double v, const std::string& where) {
  if (!(v >= 1 && v <= kMaxImageSide) || v != std::floor(v))
    throw CalibrationError(where + ": image size must be a whole number of pixels in 1.." +
                           std::to_string(int(kMaxImageSide)));
  return int(v);
}

// A 3 x 3 row-major camera matrix [[fx 0 cx] [0 fy cy] [0 0 1]].
Intrinsics from_camera_matrix(const std::vector<double>& m, const std::string& where) {
  if (m.size() != 9)
    throw CalibrationError(where + ": a camera matrix has 9 values, got " + std::to_string(m.size()));
  if (m[1] != 0) throw CalibrationError(where + ": skew (row 0, column 1) must be 0 for a pinhole camera");
  if (m[3] != 0 || m[6] != 0 || m[7] != 0 || m[8] != 1)
    throw CalibrationError(where + ": not a camera matrix (expected [[fx 0 cx] [0 fy cy] [0 0 1]])");
  Intrinsics k;
  k.fx = to_float(m[0], where);
  k.fy = to_float(m[4], where);
  k.cx = to_float(m[2], where);
  k.cy = to_float(m[5], where);
  return k;
}

bool any_nonzero(const std::vector<double>& v) {
  for (double x : v)
    if (x != 0) return true;
  return false;
}

const char* const kMatrixKeys[] = {"camera_matrix", "cameraMatrix", "K"};
const char* const kDistortionKeys[] = {"distortion_coefficients", "dist_coeffs", "distCoeffs", "D"};

template <size_t N>
bool is_one_of(std::string_view key, const char* const (&names)[N]) {
  for (const char* n : names)
    if (key == n) return true;
  return false;
}

// ---- OpenCV YAML (the subset cv::FileStorage writes for matrices) ----

struct YamlMatrix {
  bool tagged = false;  // !!opencv-matrix (else a plain mapping, as ROS camera_info files write)
  std::optional<double> rows, cols;
  std::string dt;
  std::optional<std::vector<double>> data;
};

Calibration parse_opencv_yaml(std::string_view text) {
  std::map<std::string, YamlMatrix, std::less<>> matrices;
  std::map<std::string, std::string, std::less<>> scalars;
  std::string current;  // matrix whose indented fields follow
  const auto lines = split_lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string where = "line " + std::to_string(i + 1);
    std::string_view line = lines[i];
    if (const size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    if (trim(line).empty() || line.front() == '%' || trim(line) == "---") continue;
    const bool indented = line.front() == ' ' || line.front() == '\t';
    const std::string_view body = trim(line);
    const size_t colon = body.find(':');
    if (colon == std::string_view::npos || colon == 0) throw CalibrationError(where + ": expected 'key: value'");
    const std::string key(trim(body.substr(0, colon)));
    std::string_view value = trim(body.substr(colon + 1));
    if (!indented) {
      current.clear();
      if (matrices.count(key) || scalars.count(key)) throw CalibrationError(where + ": '" + key + "' given twice");
      if (value.substr(0, 15) == "!!opencv-matrix") {
        if (!trim(value.substr(15)).empty()) throw CalibrationError(where + ": text after !!opencv-matrix");
        matrices[key].tagged = true;
        current = key;
      } else if (value.empty()) {
        matrices[key];
        current = key;
      } else {
        scalars[key] = std::string(value);
      }
      continue;
    }
    if (current.empty()) continue;  // a field of some other (unused) structure
    YamlMatrix& m = matrices[current];
    if (key == "rows" || key == "cols") {
      const auto v = number(value);
      if (!v) throw CalibrationError(where + ": " + key + " must be a number");
      (key == "rows" ? m.rows : m.cols) = *v;
    } else if (key == "dt") {
      m.dt = std::string(value);
    } else if (key == "data") {
      if (m.data) throw CalibrationError(where + ": data given twice");
      if (value.empty() || value.front() != '[') throw CalibrationError(where + ": data must start with '['");
      std::string all(value.substr(1));
      while (all.find(']') == std::string::npos) {
        if (++i >= lines.size()) throw CalibrationError(where + ": data has no closing ']'");
        all += ' ';
        all += std::string(lines[i]);
      }
      const size_t close = all.find(']');
      if (!trim(std::string_view(all).substr(close + 1)).empty())
        throw CalibrationError(where + ": text after the closing ']' of data");
      m.data = numbers(std::string_view(all).substr(0, close), where);
    } else if (m.tagged) {
      throw CalibrationError(where + ": unknown matrix field '" + key + "'");
    }
  }
  Calibration c;
  c.format = "opencv-yaml";
  const YamlMatrix* camera = nullptr;
  std::string camera_key;
  for (const auto& [key, m] : matrices) {
    if (is_one_of(key, kMatrixKeys)) {
      if (camera) throw CalibrationError("both '" + camera_key + "' and '" + key + "' are given");
      camera = &m;
      camera_key = key;
    } else if (is_one_of(key, kDistortionKeys)) {
      if (!m.data) throw CalibrationError("'" + key + "' has no data");
      c.distorted = c.distorted || any_nonzero(*m.data);
    }
  }
  if (!camera) throw CalibrationError("no camera_matrix (or cameraMatrix, K) matrix");
  if (camera->rows != 3.0 || camera->cols != 3.0) throw CalibrationError("'" + camera_key + "' must have rows 3 and cols 3");
  if ((camera->tagged || !camera->dt.empty()) && camera->dt != "d" && camera->dt != "f")
    throw CalibrationError("'" + camera_key + "': dt must be d or f");
  if (!camera->data) throw CalibrationError("'" + camera_key + "' has no data");
  c.K = from_camera_matrix(*camera->data, "'" + camera_key + "'");
  const bool has_w = scalars.count("image_width") != 0, has_h = scalars.count("image_height") != 0;
  if (has_w != has_h) throw CalibrationError("give both image_width and image_height, or neither");
  if (has_w) {
    const auto w = number(scalars.at("image_width")), h = number(scalars.at("image_height"));
    if (!w || !h) throw CalibrationError("image_width and image_height must be numbers");
    c.width = image_side(*w, "image_width");
    c.height = image_side(*h, "image_height");
  }
  return c;
}

// ---- OpenCV JSON ----

double json_number(const nlohmann::json& x, const std::string& where) {
  if (!x.is_number()) throw CalibrationError(where + ": values must be numbers");
  const double d = x.get<double>();
  if (!std::isfinite(d)) throw CalibrationError(where + ": values must be finite");
  return d;
}

// A flat array, an array of rows, or cv::FileStorage's {"rows", "cols", "data"}.
std::vector<double> json_values(const nlohmann::json& v, const std::string& where) {
  std::vector<double> out;
  if (v.is_object()) {
    if (!v.contains("data") || !v.at("data").is_array()) throw CalibrationError(where + ": an object needs a 'data' array");
    for (const auto& x : v.at("data")) out.push_back(json_number(x, where));
    int64_t dims[2] = {-1, -1};
    for (int d = 0; d < 2; ++d) {
      const char* name = d == 0 ? "rows" : "cols";
      if (!v.contains(name)) continue;
      if (!v.at(name).is_number_integer() || v.at(name).get<int64_t>() < 1 || v.at(name).get<int64_t>() > 64)
        throw CalibrationError(where + ": " + name + " must be an integer in 1..64");
      dims[d] = v.at(name).get<int64_t>();
    }
    if (dims[0] > 0 && dims[1] > 0 && dims[0] * dims[1] != int64_t(out.size()))
      throw CalibrationError(where + ": rows x cols does not match the data");
    return out;
  }
  if (!v.is_array()) throw CalibrationError(where + ": expected an array or {rows, cols, data}");
  for (const auto& row : v) {
    if (!row.is_array()) {
      out.push_back(json_number(row, where));
      continue;
    }
    for (const auto& x : row) out.push_back(json_number(x, where));
  }
  return out;
}

// 9 flat values, 3 rows of 3, or {rows: 3, cols: 3, data: [9]}.
std::vector<double> json_camera_matrix(const nlohmann::json& v, const std::string& where) {
  const auto m = json_values(v, where);
  bool shaped = m.size() == 9;
  if (v.is_array() && v.size() == 3) {
    for (const auto& row : v) shaped = shaped && row.is_array() && row.size() == 3;
  } else if (v.is_array()) {
    shaped = shaped && v.size() == 9;
  } else {
    shaped = shaped && v.contains("rows") && v.contains("cols") && v.at("rows") == 3 && v.at("cols") == 3;
  }
  if (!shaped) throw CalibrationError(where + ": must be 3 rows of 3 values, 9 values or {rows: 3, cols: 3, data}");
  return m;
}

Calibration parse_opencv_json(std::string_view text) {
  const auto doc = nlohmann::json::parse(text.begin(), text.end(), nullptr, false);
  if (doc.is_discarded()) throw CalibrationError("not valid JSON");
  if (!doc.is_object()) throw CalibrationError("JSON calibration must be an object");
  Calibration c;
  c.format = "opencv-json";
  std::string camera_key;
  for (const char* key : kMatrixKeys) {
    if (!doc.contains(key)) continue;
    if (!camera_key.empty()) throw CalibrationError("both '" + camera_key + "' and '" + key + "' are given");
    camera_key = key;
  }
  if (camera_key.empty()) throw CalibrationError("no camera_matrix (or cameraMatrix, K) key");
  const auto m = json_camera_matrix(doc.at(camera_key), "'" + camera_key + "'");
  c.K = from_camera_matrix(m, "'" + camera_key + "'");
  for (const char* key : kDistortionKeys)
    if (doc.contains(key)) c.distorted = c.distorted || any_nonzero(json_values(doc.at(key), std::string("'") + key + "'"));
  const bool has_w = doc.contains("image_width"), has_h = doc.contains("image_height");
  if (has_w != has_h) throw CalibrationError("give both image_width and image_height, or neither");
  if (has_w) {
    if (!doc.at("image_width").is_number() || !doc.at("image_height").is_number())
      throw CalibrationError("image_width and image_height must be numbers");
    c.width = image_side(doc.at("image_width").get<double>(), "image_width");
    c.height = image_side(doc.at("image_height").get<double>(), "image_height");
  }
  return c;
}

// ---- KITTI calib.txt ----

Calibration parse_kitti(std::string_view text) {
  std::optional<std::vector<double>> p, size;
  std::string p_key;
  const auto lines = split_lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string where = "line " + std::to_string(i + 1);
    const std::string_view line = trim(lines[i]);
    if (line.empty()) continue;
    const size_t colon = line.find(':');
    if (colon == std::string_view::npos) throw CalibrationError(where + ": expected 'NAME: values'");
    const std::string_view key = trim(line.substr(0, colon));
    if (key == "P2" || key == "P_rect_02") {
      if (p) throw CalibrationError(where + ": a second " + std::string(key) + " (already have " + p_key + ")");
      p = numbers(line.substr(colon + 1), where);
      p_key = std::string(key);
      if (p->size() != 12)
        throw CalibrationError(where + ": " + p_key + " has 12 values (3 x 4), got " + std::to_string(p->size()));
    } else if (key == "S_rect_02") {
      size = numbers(line.substr(colon + 1), where);
      if (size->size() != 2) throw CalibrationError(where + ": S_rect_02 has 2 values (width height)");
    }
  }
  if (!p) throw CalibrationError("no P2 (or P_rect_02) line");
  const auto& m = *p;
  // [fx 0 cx tx; 0 fy cy ty; 0 0 1 tz]: the left 3 x 3 is the camera matrix.
  Calibration c;
  c.format = "kitti";
  c.K = from_camera_matrix({m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]}, p_key);
  if (size) {
    c.width = image_side((*size)[0], "S_rect_02");
    c.height = image_side((*size)[1], "S_rect_02");
  }
  return c;
}

// ---- COLMAP cameras.txt ----

struct ColmapModelParams {
  const char* name;
  size_t count;
  bool single_focal;  // params start f, cx, cy (else fx, fy, cx, cy)
};
constexpr ColmapModelParams kColmapModels[] = {
    {"SIMPLE_PINHOLE", 3, true}, {"PINHOLE", 4, false}, {"SIMPLE_RADIAL", 4, true},
    {"RADIAL", 5, true},         {"OPENCV", 8, false},  {"FULL_OPENCV", 12, false},
};

Calibration parse_colmap_cameras(std::string_view text) {
  std::optional<Calibration> found;
  const auto lines = split_lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string where = "line " + std::to_string(i + 1);
    const std::string_view line = trim(lines[i]);
    if (line.empty() || line.front() == '#') continue;
    std::vector<std::string_view> tok;
    for (size_t a = 0; a < line.size();) {
      while (a < line.size() && (line[a] == ' ' || line[a] == '\t')) ++a;
      size_t b = a;
      while (b < line.size() && line[b] != ' ' && line[b] != '\t') ++b;
      if (b > a) tok.push_back(line.substr(a, b - a));
      a = b;
    }
    if (found) throw CalibrationError(where + ": a second camera; give a cameras.txt with exactly one");
    if (tok.size() < 4) throw CalibrationError(where + ": expected CAMERA_ID MODEL WIDTH HEIGHT PARAMS...");
    const ColmapModelParams* model = nullptr;
    for (const auto& m : kColmapModels)
      if (tok[1] == m.name) model = &m;
    if (!model)
      throw CalibrationError(where + ": camera model " + std::string(tok[1]) +
                             " is not supported (SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL, OPENCV, FULL_OPENCV)");
    if (tok.size() != 4 + model->count)
      throw CalibrationError(where + ": " + model->name + " has " + std::to_string(model->count) + " parameters, got " +
                             std::to_string(tok.size() - 4));
    if (!number(tok[0])) throw CalibrationError(where + ": CAMERA_ID must be a number");
    std::vector<double> v;
    for (size_t t = 2; t < tok.size(); ++t) {
      const auto x = number(tok[t]);
      if (!x) throw CalibrationError(where + ": '" + std::string(tok[t]) + "' is not a finite number");
      v.push_back(*x);
    }
    Calibration c;
    c.format = "colmap";
    c.width = image_side(v[0], where + ": WIDTH");
    c.height = image_side(v[1], where + ": HEIGHT");
    const double* p = v.data() + 2;
    const size_t first_extra = model->single_focal ? 3 : 4;
    c.K.fx = to_float(p[0], where);
    c.K.fy = to_float(model->single_focal ? p[0] : p[1], where);
    // COLMAP puts the top-left pixel's centre at (0.5, 0.5).
    c.K.cx = to_float(p[first_extra - 2] - 0.5, where);
    c.K.cy = to_float(p[first_extra - 1] - 0.5, where);
    for (size_t k = first_extra; k < model->count; ++k) c.distorted = c.distorted || p[k] != 0;
    found = c;
  }
  if (!found) throw CalibrationError("no camera line");
  return *found;
}

bool has_kitti_key(std::string_view text) {
  for (std::string_view line : split_lines(text)) {
    line = trim(line);
    if (line.substr(0, 3) == "P2:" || line.substr(0, 10) == "P_rect_02:") return true;
  }
  return false;
}

}  // namespace

Calibration parse_intrinsics_list(std::string_view text) {
  std::vector<double> v;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const auto x = number(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (!x) throw CalibrationError("--intrinsics wants fx,fy,cx,cy (four finite numbers), got '" + std::string(text) + "'");
    v.push_back(*x);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (v.size() != 4)
    throw CalibrationError("--intrinsics wants fx,fy,cx,cy (four finite numbers), got " + std::to_string(v.size()));
  Calibration c;
  c.format = "list";
  c.K.fx = to_float(v[0], "--intrinsics");
  c.K.fy = to_float(v[1], "--intrinsics");
  c.K.cx = to_float(v[2], "--intrinsics");
  c.K.cy = to_float(v[3], "--intrinsics");
  return c;
}

Calibration parse_calibration(std::string_view text) {
  const std::string_view body = trim(text);
  if (body.empty()) throw CalibrationError("empty calibration file");
  if (body.front() == '{') return parse_opencv_json(body);
  if (body.substr(0, 5) == "%YAML" || text.find("!!opencv-matrix") != std::string_view::npos ||
      text.find("camera_matrix:") != std::string_view::npos)
    return parse_opencv_yaml(text);
  if (has_kitti_key(text)) return parse_kitti(text);
  return parse_colmap_cameras(text);
}

}  // namespace longstream::pose
