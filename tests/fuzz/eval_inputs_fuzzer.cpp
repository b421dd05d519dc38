// Fuzzes the readers of `longstream eval`'s ground-truth files: trajectories (w2c,
// KITTI, TUM text) and point clouds (binary PLY, .npy), and the dataset evaluation's
// per-frame path (a predicted depth .npy through the evaluation grid, the pooled depth
// metrics, GT-cloud unprojection, budget and voxel filter). The first input byte picks the
// reader, the rest is the file. Each reader must return or throw std::runtime_error
// naming the file; no crash, no undefined behaviour, and no allocation that the file's
// size does not justify (a tiny file must not make it reserve gigabytes).
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "engine/eval/depth_metrics.hpp"
#include "engine/eval/eval_grid.hpp"
#include "engine/eval/gt_point_cloud.hpp"
#include "engine/eval/npy_reader.hpp"
#include "engine/eval/ply_reader.hpp"
#include "engine/eval/point_cloud_metrics.hpp"
#include "engine/eval/trajectory_files.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {

namespace {

// The readers take paths: the input goes to one in-memory file (memfd, opened through
// /proc/self/fd) per process, rewritten for each input; a file in /tmp only if that fails.
std::string scratch_file(const uint8_t* data, size_t size) {
  static const int fd = ::memfd_create("longstream_fuzz_eval", 0);
  static const std::string path =
      fd >= 0 ? "/proc/self/fd/" + std::to_string(fd)
              : (std::filesystem::temp_directory_path() / ("longstream_fuzz_eval_" + std::to_string(::getpid()))).string();
  if (fd >= 0) {
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
      throw std::logic_error("cannot write the scratch file " + path);
    return path;
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::logic_error("cannot write the scratch file " + path);
  const bool ok = std::fwrite(data, 1, size, f) == size;
  std::fclose(f);
  if (!ok) throw std::logic_error("cannot write the scratch file " + path);
  return path;
}

// Kind 5: 8 header bytes (GT map rows and columns, model size, patch size, delta
// threshold, mask on/off, GT budget, voxel size), then a predicted depth .npy. The GT map
// and the intrinsics take their values from the prediction's, cycled, NaN/inf included.
bool dataset_maps(const uint8_t* h, const uint8_t* data, size_t size) {
  const eval::NpyArray a = eval::read_npy(scratch_file(data, size));
  // As read_depth_npy: 2-D, bounded (a fuzzer's npy is small anyway).
  if (a.shape.size() != 2 || a.shape[0] <= 0 || a.shape[1] <= 0 || a.shape[0] > 512 || a.shape[1] > 512) return false;
  eval::Map2D<float> pred{int(a.shape[0]), int(a.shape[1]), {}};
  for (double v : a.values) pred.values.push_back(static_cast<float>(v));
  eval::Map2D<float> gt{1 + h[0] % 48, 1 + h[1] % 48, {}};
  eval::Map2D<uint8_t> mask{gt.height, gt.width, {}};
  for (size_t i = 0; i < size_t(gt.height) * size_t(gt.width); ++i) {
    gt.values.push_back(pred.values[i % pred.values.size()]);
    mask.values.push_back(static_cast<uint8_t>(i * 37 + h[5]));
  }
  const int model_size = 1 + h[2] * 4, patch = 1 + h[3] % 32;
  eval::Map2D<float> gt_on_grid;
  eval::Map2D<uint8_t> mask_on_grid;
  try {
    gt_on_grid = eval::prepare_map_for_eval(gt, model_size, {pred.height, pred.width}, patch);
    mask_on_grid = eval::prepare_map_for_eval(mask, model_size, {pred.height, pred.width}, patch);
  } catch (const std::invalid_argument&) {
    return false;  // no evaluation grid for these sizes: the evaluation's own error
  }
  if (gt_on_grid.height != pred.height || gt_on_grid.width != pred.width ||
      gt_on_grid.values.size() != pred.values.size() || mask_on_grid.values.size() != pred.values.size())
    throw InvariantError("prepared map not on the prediction's grid");
  eval::DepthMetricsAccumulator acc(1.0 + h[4] / 64.0);
  acc.add_frame(pred, gt_on_grid, (h[5] & 1) ? &mask_on_grid : nullptr);
  if (const auto m = acc.result()) {
    if (m->num_valid_pixels == 0 || m->num_valid_pixels > pred.values.size() || !(m->rel_delta >= 0) ||
        !(m->rel_delta <= 1) || !(m->abs_rel >= 0))
      throw InvariantError("depth metrics out of range");
  }
  eval::PinholeW2C cam;
  cam.fx = pred.values[0];
  cam.fy = pred.values[1 % pred.values.size()];
  cam.cx = pred.values[2 % pred.values.size()];
  cam.cy = pred.values[3 % pred.values.size()];
  cam.t = {pred.values[4 % pred.values.size()], 0, 1};
  const auto points = eval::depth_to_world_points(gt, (h[5] & 2) ? &mask : nullptr, cam);
  if (points.size() % 3 || points.size() > 3 * gt.values.size()) throw InvariantError("GT cloud of the wrong size");
  eval::GtCloudBuilder cloud(1 + h[6] % 64);
  cloud.add_frame(points);
  cloud.add_frame(points);
  if (cloud.points().size() > 2 * 3 * cloud.per_frame_budget()) throw InvariantError("GT cloud over its budget");
  const auto pts = eval::to_points3d(cloud.points());
  const auto kept = eval::voxel_filter(pts, std::ldexp(1.0, h[7] % 64 - 40));
  if (kept.size() > pts.size() || (!pts.empty() && kept.empty())) throw InvariantError("voxel filter lost or made points");
  return true;
}

}  // namespace

bool eval_inputs(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const uint8_t kind = data[0] % 6;
  ++data;
  --size;
  try {
    if (kind < 3) {
      const eval::TrajectoryFormat formats[3] = {eval::TrajectoryFormat::W2C, eval::TrajectoryFormat::Kitti,
                                                 eval::TrajectoryFormat::Tum};
      for (const eval::TrajectoryEntry& e : eval::read_trajectory(scratch_file(data, size), formats[kind])) {
        if (!std::isfinite(e.timestamp)) throw InvariantError("trajectory entry with a non-finite timestamp");
        for (double x : e.c2w.position)
          if (!std::isfinite(x)) throw InvariantError("trajectory entry with a non-finite position");
      }
    } else if (kind == 3) {
      const eval::PlyCloud cloud = eval::read_ply(scratch_file(data, size));
      if (cloud.xyz.size() % 3 || (!cloud.rgb.empty() && cloud.rgb.size() != cloud.xyz.size()))
        throw InvariantError("PLY cloud with inconsistent xyz/rgb sizes");
    } else if (kind == 5) {
      if (size < 8) return false;
      return dataset_maps(data, data + 8, size - 8);
    } else {
      const eval::NpyArray a = eval::read_npy(scratch_file(data, size));
      size_t count = 1;
      for (int64_t d : a.shape) count *= static_cast<size_t>(d);
      if (count != a.values.size()) throw InvariantError("npy array whose values do not match its shape");
    }
    return true;
  } catch (const std::runtime_error&) {  // InvariantError is a logic_error: it escapes
    return false;
  }
}

}  // namespace longstream::fuzz
