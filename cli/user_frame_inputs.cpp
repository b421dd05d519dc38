#include "cli/user_frame_inputs.hpp"

#include <filesystem>

namespace longstream::cli {

void UserFrameInputs::apply_to(io::FrameResult& r) const {
  r.source_width = source_width;
  r.source_height = source_height;
  r.source_name = source_name;
  r.known_intrinsics = known_intrinsics;
  if (!mask.empty()) r.sky_mask = mask;
}

UserInputs::UserInputs(const io::ParsedArgs& args, bool quiet) : camera_(KnownCamera::from_args(args, quiet)) {
  if (args.has("--masks")) {
    masks_dir_ = args.get("--masks");
    masks_.emplace(masks_dir_);
  }
}

UserFrameInputs UserInputs::for_frame(const io::Frame& f, int model_width, int model_height) {
  UserFrameInputs u;
  u.source_width = f.source_width;
  u.source_height = f.source_height;
  // Image files are matched by path; video frames by their name (frame_NNNNNN).
  const std::filesystem::path src(f.source);
  const bool image_file = src.stem().string() == f.name;
  u.source_name = image_file ? (src.parent_path().filename() / src.filename()).string() : f.name;
  if (camera_) u.known_intrinsics = camera_->model_intrinsics(f.source_width, f.source_height, model_width, model_height);
  if (masks_) {
    u.mask = masks_->load(u.source_name, f.source_width, f.source_height, model_width, model_height);
  }
  return u;
}

void UserInputs::describe(nlohmann::json& summary, const io::PointFilter& filter) const {
  summary["intrinsics"]["used"] = camera_ ? "given" : "predicted";
  if (camera_) summary["intrinsics"]["given"] = camera_->describe();
  summary["point_filter"] = point_filter_json(filter, masks_dir_);
}

}  // namespace longstream::cli
