#include "engine/eval/point_cloud_file.hpp"

#include <filesystem>
#include <stdexcept>

#include "engine/eval/npy_reader.hpp"
#include "engine/eval/ply_reader.hpp"

namespace longstream::eval {

std::vector<Point3d> read_point_cloud(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".ply") return to_points3d(read_ply(path).xyz);
  if (ext != ".npy") throw std::runtime_error(path + ": point clouds must be .ply or .npy");
  const NpyArray a = read_npy(path);
  if (a.shape.empty() || a.shape.back() != 3) throw std::runtime_error(path + ": expected an N x 3 array");
  std::vector<Point3d> out(a.values.size() / 3);
  for (size_t i = 0; i < out.size(); ++i) out[i] = {a.values[3 * i], a.values[3 * i + 1], a.values[3 * i + 2]};
  return out;
}

}  // namespace longstream::eval
