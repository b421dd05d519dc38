#include "io/writers/colmap_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <unordered_map>

#include "io/formats/atomic_file.hpp"
#include "io/formats/file_write.hpp"
#include "io/formats/colmap_model.hpp"
#include "io/formats/writer_state.hpp"
#include "io/writers/image_files.hpp"

namespace longstream::io {

namespace fs = std::filesystem;

namespace {

const char kMarker[] = "longstream_export.json";

void make_dirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw WriteFailed(p.string(), ec.message());
}

void write_json(const fs::path& path, const nlohmann::json& doc) { write_file_atomically(path.string(), doc.dump(2) + "\n"); }

std::string image_name(int64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(index));
  return name;
}

}  // namespace

void ColmapExport::check_folder(const ColmapExportOptions& options) {
  const fs::path root(options.dir);
  std::error_code ec;
  if (!fs::exists(root, ec)) return;
  if (!fs::is_directory(root, ec)) throw std::runtime_error("COLMAP folder " + options.dir + " is not a folder");
  if (fs::is_empty(root, ec)) return;
  if (!fs::exists(root / kMarker))
    throw std::runtime_error("COLMAP folder " + options.dir +
                             " is not empty and holds no earlier export (no longstream_export.json); choose "
                             "another folder");
  if (!options.overwrite)
    throw std::runtime_error("COLMAP folder " + options.dir + " holds an earlier export (use --overwrite to replace it)");
}

ColmapExport::ColmapExport(const ColmapExportOptions& options) : options_(options) {
  check_folder(options);
  const fs::path root(options.dir);
  std::error_code ec;
  if (fs::exists(root, ec) && !fs::is_empty(root, ec)) {
    // An earlier export, and --overwrite: only what an export writes goes.
    for (const char* name : {"images", "sparse", kMarker, "points3D.spill"}) {
      fs::remove_all(root / name, ec);
      if (ec) throw std::runtime_error("cannot remove " + (root / name).string() + ": " + ec.message());
    }
  }
  make_dirs(root / "images");
  make_dirs(root / "sparse" / "0");
  write_json(root / kMarker, {{"complete", false}});
  cloud_ = make_cloud();
}

ColmapExport::ColmapExport(const ColmapExportOptions& options, std::istream& state) : options_(options) {
  StateIn in(state);
  in.tag("CLMP");
  frames_ = in.vec<FrameInfo>();
  remove_partial_files(options.dir);
  cloud_ = make_cloud();
  cloud_->restore(state);
}

ColmapExport::~ColmapExport() = default;

std::unique_ptr<MergedPointCloud> ColmapExport::make_cloud() const {
  // Seed 1, as the merged dpt_unproj cloud: the same points when the budget is the same.
  return std::make_unique<MergedPointCloud>(options_.max_points, 0.0f, 1,
                                            (fs::path(options_.dir) / "points3D.spill").string(),
                                            MergedSelection::Official, true);
}

void ColmapExport::save(std::ostream& state) {
  StateOut out(state);
  out.tag("CLMP");
  out.vec(frames_);
  cloud_->save(state);
}

void ColmapExport::add_frame(const ColmapFrame& f) {
  const size_t n = size_t(f.height) * size_t(f.width);
  if (f.height <= 0 || f.width <= 0 || f.rgb.size() != 3 * n || f.world.size() != 3 * n || f.selected.size() != n ||
      (!f.conf.empty() && f.conf.size() != n))
    throw std::invalid_argument("COLMAP export: frame " + std::to_string(f.index) + " has inconsistent array sizes");
  if (f.index < 0 || f.index >= int64_t(UINT32_MAX) - 1)
    throw std::invalid_argument("COLMAP export: frame index " + std::to_string(f.index) + " out of range");
  if (!frames_.empty() && (f.height != frames_[0].height || f.width != frames_[0].width))
    throw std::invalid_argument("COLMAP export: frame " + std::to_string(f.index) + " has another size than frame " +
                                std::to_string(frames_[0].index));
  write_rgb_png((fs::path(options_.dir) / "images" / image_name(f.index)).string(), f.rgb, f.height, f.width);
  cloud_->add(f.world, f.rgb, f.conf, f.selected, uint32_t(f.index));
  frames_.push_back({f.index, f.height, f.width, f.w2c, f.K});
}

nlohmann::json ColmapExport::finish(const nlohmann::json& extra) {
  cloud_->select();
  ColmapModel model;
  std::unordered_map<int64_t, size_t> image_of;  // frame index -> position in model.images
  double sum[4] = {0, 0, 0, 0};
  for (const auto& f : frames_) {
    sum[0] += f.K.fx;
    sum[1] += f.K.fy;
    sum[2] += f.K.cx;
    sum[3] += f.K.cy;
  }
  const double count = double(std::max<size_t>(1, frames_.size()));
  const pose::Intrinsics mean{float(sum[0] / count), float(sum[1] / count), float(sum[2] / count),
                              float(sum[3] / count)};
  std::vector<pose::Intrinsics> camera_of_image;
  for (const auto& f : frames_) {
    if (image_of.count(f.index)) throw std::invalid_argument("COLMAP export: frame " + std::to_string(f.index) + " given twice");
    image_of[f.index] = model.images.size();
    const uint32_t id = uint32_t(f.index + 1);
    const pose::Intrinsics K = options_.shared_camera ? mean : f.K;
    if (!options_.shared_camera || model.cameras.empty())
      model.cameras.push_back({options_.shared_camera ? 1u : id, uint64_t(f.width), uint64_t(f.height), double(K.fx),
                               double(K.fy), double(K.cx) + 0.5, double(K.cy) + 0.5});
    ColmapImage im;
    im.id = id;
    im.camera_id = model.cameras.back().id;
    std::array<double, 9> R;
    for (int k = 0; k < 9; ++k) R[size_t(k)] = f.w2c.R[size_t(k)];
    im.qvec = rotation_to_colmap_quaternion(R);
    im.tvec = {f.w2c.t[0], f.w2c.t[1], f.w2c.t[2]};
    im.name = image_name(f.index);
    model.images.push_back(std::move(im));
    camera_of_image.push_back(K);
  }
  const auto& xyz = cloud_->xyz();
  const auto& rgb = cloud_->rgb();
  const auto& origins = cloud_->origins();
  model.points.resize(origins.size());
  double error_sum = 0, error_max = 0;
  for (size_t k = 0; k < origins.size(); ++k) {
    const size_t i = image_of.at(int64_t(origins[k].frame));
    const FrameInfo& f = frames_[i];
    ColmapImage& im = model.images[i];
    const double x = double(origins[k].pixel % uint32_t(f.width)) + 0.5;
    const double y = double(origins[k].pixel / uint32_t(f.width)) + 0.5;
    ColmapPoint3D& p = model.points[k];
    p.id = k + 1;
    p.xyz = {xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
    p.rgb = {rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]};
    p.image_id = im.id;
    p.point2D_idx = uint32_t(im.points2D.size());
    im.points2D.push_back({x, y, int64_t(p.id)});
    // The measured reprojection error with the camera written for this image.
    double c[3];
    for (int r = 0; r < 3; ++r)
      c[r] = double(f.w2c.R[size_t(3 * r)]) * p.xyz[0] + double(f.w2c.R[size_t(3 * r + 1)]) * p.xyz[1] +
             double(f.w2c.R[size_t(3 * r + 2)]) * p.xyz[2] + double(f.w2c.t[size_t(r)]);
    const pose::Intrinsics& K = camera_of_image[i];
    const double px = double(K.fx) * c[0] / c[2] + double(K.cx) + 0.5;
    const double py = double(K.fy) * c[1] / c[2] + double(K.cy) + 0.5;
    p.error = std::hypot(px - x, py - y);
    if (!std::isfinite(p.error)) p.error = -1;  // COLMAP's "unknown"
    else {
      error_sum += p.error;
      error_max = std::max(error_max, p.error);
    }
  }
  const std::string sparse = (fs::path(options_.dir) / "sparse" / "0").string();
  if (options_.text) write_colmap_text(model, sparse);
  else write_colmap_binary(model, sparse);
  nlohmann::json report = extra.is_object() ? extra : nlohmann::json::object();
  report["complete"] = true;
  report["format"] = options_.text ? "text" : "binary";
  report["camera_model"] = "PINHOLE";
  report["shared_camera"] = options_.shared_camera;
  report["cameras"] = model.cameras.size();
  report["images"] = model.images.size();
  report["points3D"] = model.points.size();
  report["points_offered"] = cloud_->offered();
  report["max_points"] = options_.max_points;
  report["points_from"] = "depth unprojection (dpt_unproj), track length 1";
  report["mean_reprojection_error_px"] = model.points.empty() ? 0.0 : error_sum / double(model.points.size());
  report["max_reprojection_error_px"] = error_max;
  write_json(fs::path(options_.dir) / kMarker, report);
  return report;
}

}  // namespace longstream::io
