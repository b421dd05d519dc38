#include "cli/dataset/dataset_layout.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "io/sources/frame_source.hpp"

namespace longstream::cli {

namespace fs = std::filesystem;

namespace {

bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::vector<fs::path> sorted_children(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (is_dir(e.path()) && e.path().filename().string()[0] != '.') out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

// Folders below `dir` that have images/, not descending into one (depth-limited: a
// dataset tree, not a whole disk).
void find_sequences(const fs::path& dir, int depth, std::vector<DatasetSequence>& out) {
  for (const auto& child : sorted_children(dir)) {
    if (is_dir(child / "images")) {
      out.push_back({child.filename().string(), child.string()});
    } else if (depth < 4) {
      find_sequences(child, depth + 1, out);
    }
  }
}

bool holds_images(const fs::path& dir) {
  try {
    return !io::list_image_files(dir.string()).empty();
  } catch (const io::FrameSourceError&) {
    return false;
  }
}

}  // namespace

std::vector<DatasetSequence> list_dataset_sequences(const std::string& meta_root, const std::string& data_roots_file) {
  const fs::path root(meta_root);
  if (!is_dir(root)) throw DatasetError(meta_root + ": not a folder");
  if (is_dir(root / "images")) return {{fs::absolute(root).lexically_normal().filename().string(), root.string()}};

  std::vector<std::string> candidates;
  if (!data_roots_file.empty()) candidates.push_back(data_roots_file);
  for (const char* name : {"data_roots.txt", "train_data_roots.txt", "validate_data_roots.txt"})
    candidates.push_back(name);
  for (const auto& name : candidates) {
    const fs::path list = fs::path(name).is_absolute() ? fs::path(name) : root / name;
    if (!is_file(list)) continue;
    std::ifstream in(list);
    if (!in) throw DatasetError(list.string() + ": cannot read");
    std::vector<DatasetSequence> out;
    std::string line;
    int line_no = 0;
    while (std::getline(in, line)) {
      ++line_no;
      const std::string entry = trim(line);
      if (entry.empty() || entry[0] == '#') continue;
      fs::path p;
      if (entry.find('/') == std::string::npos) {
        p = root / entry;
      } else {
        p = fs::path(entry).is_absolute() || !is_dir(root / entry) ? fs::path(entry) : root / entry;
      }
      if (!is_dir(p))
        throw DatasetError(list.string() + ":" + std::to_string(line_no) + ": sequence '" + entry +
                           "' is not a folder (" + p.string() + ")");
      std::string seq_name = fs::path(entry).lexically_normal().filename().string();
      if (seq_name.empty()) seq_name = fs::path(entry).lexically_normal().parent_path().filename().string();
      out.push_back({seq_name, p.string()});
    }
    if (out.empty()) throw DatasetError(list.string() + ": lists no sequences");
    return out;
  }

  std::vector<DatasetSequence> out;
  find_sequences(root, 0, out);
  if (out.empty())
    for (const auto& child : sorted_children(root))
      if (holds_images(child)) out.push_back({child.filename().string(), child.string()});
  if (out.empty())
    throw DatasetError(meta_root + ": no sequences (no data_roots.txt, no folder with images/, no folder of images)");
  return out;
}

SequenceFrames sequence_frames(const DatasetSequence& seq, const std::string& camera, size_t stride,
                               size_t max_frames) {
  SequenceFrames f;
  const fs::path images = fs::path(seq.root) / "images";
  try {
    const bool named = !camera.empty() && is_dir(images / camera);
    f.image_dir = io::resolve_image_dir(seq.root, named ? camera : "");
    const auto all = io::list_image_files(f.image_dir);
    for (size_t i = 0; i < all.size(); i += std::max<size_t>(stride, 1)) {
      if (max_frames && f.images.size() >= max_frames) break;
      f.images.push_back(all[i]);
    }
  } catch (const io::FrameSourceError& e) {
    throw DatasetError(std::string(e.what()));
  }
  if (f.images.empty()) throw DatasetError(seq.root + ": no images (looked for *.png, then *.jpg, then *.jpeg)");
  const fs::path dir(f.image_dir);
  if (fs::path(f.image_dir).parent_path().filename() == "images") f.camera = dir.filename().string();
  // GT keys: the file stems; when stems repeat (one image per sub-folder, the official
  // nested rule), the sub-folder names.
  std::set<std::string> stems;
  for (const auto& img : f.images) stems.insert(fs::path(img).stem().string());
  const bool repeated = stems.size() != f.images.size();
  for (const auto& img : f.images)
    f.keys.push_back(repeated ? fs::path(img).parent_path().filename().string() : fs::path(img).stem().string());
  return f;
}

std::optional<GtCameraFiles> gt_camera_files(const DatasetSequence& seq, const std::string& camera) {
  const fs::path root(seq.root);
  if (!camera.empty()) {
    const fs::path dir = root / "cameras" / camera;
    if (is_file(dir / "extri.yml")) return GtCameraFiles{(dir / "extri.yml").string(), (dir / "intri.yml").string()};
  }
  if (is_file(root / "extri.yml")) return GtCameraFiles{(root / "extri.yml").string(), (root / "intri.yml").string()};
  return std::nullopt;
}

std::optional<std::string> gt_depth_root(const DatasetSequence& seq, const std::string& camera) {
  const fs::path depths = fs::path(seq.root) / "depths";
  if (!camera.empty() && is_dir(depths / camera)) return (depths / camera).string();
  if (is_dir(depths)) return depths.string();
  return std::nullopt;
}

std::optional<std::string> gt_depth_file(const std::string& depth_root, const std::string& image_dir,
                                         const std::string& image) {
  const fs::path img(image), root(depth_root);
  const std::string stem = img.stem().string();
  fs::path rel = img.lexically_relative(image_dir);
  if (rel.empty() || *rel.begin() == "..") rel = img.filename();
  for (const fs::path& p : {root / (stem + ".exr"), root / rel.replace_extension(".exr"), root / stem / (stem + ".exr")})
    if (is_file(p)) return p.string();
  return std::nullopt;
}

std::string sky_mask_file(const std::string& pred_seq_dir, const std::string& image_dir, const std::string& image) {
  fs::path dir = fs::path(image_dir).lexically_normal();
  if (dir.filename().empty()) dir = dir.parent_path();  // "images/00/"
  const std::string parent = dir.filename().string();
  return (fs::path(pred_seq_dir) / "sky_masks" / (parent + "__" + fs::path(image).filename().string())).string();
}

}  // namespace longstream::cli
