#pragma once
// The official "generalizable" dataset layout (../shared/golden/eval_dataset/README.md
// section 4.2): a meta root listing sequences, each with images/<camera>/ and ground truth
// beside it. Shared by `run --dataset` and `eval --dataset`. Errors are DatasetError, one
// line naming the path.
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace longstream::cli {

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DatasetSequence {
  std::string name;  // the last path component: names the outputs (OUT/<name>/)
  std::string root;  // the sequence folder (holds images/ or the images themselves)
};

// The sequences of `meta_root`, in order:
// - meta_root/images/ exists: meta_root itself is the one sequence;
// - else the first existing list file of `data_roots_file` (if given), data_roots.txt,
//   train_data_roots.txt, validate_data_roots.txt: one entry per line, '#' lines and blank
//   lines ignored; a plain name is meta_root/<name>; an entry with '/' is tried below
//   meta_root, then (as the official loader reads it) relative to the current directory;
// - else every folder below meta_root that has an images/ folder (sorted, not descending
//   into a sequence);
// - else every sub-folder of meta_root that holds images directly (a plain folder of
//   sequence folders).
// A listed entry that does not exist is an error; so is a meta root with no sequence.
std::vector<DatasetSequence> list_dataset_sequences(const std::string& meta_root,
                                                    const std::string& data_roots_file = "");

struct SequenceFrames {
  std::string image_dir;              // the folder the images were listed from
  std::string camera;                 // its name when its parent is images/, else ""
  std::vector<std::string> images;    // after stride and max_frames
  std::vector<std::string> keys;      // GT key per image: the file stem (its folder's name
                                      // when stems repeat)
};

// The image list of a sequence as the official loader builds it (images/<camera> if
// given and present, else images/ or its first camera folder; png, else jpg, else jpeg;
// then [::stride][:max_frames]). Throws DatasetError when it holds no images.
SequenceFrames sequence_frames(const DatasetSequence& seq, const std::string& camera, size_t stride,
                               size_t max_frames);

// Ground-truth camera files: cameras/<camera>/extri.yml (+ intri.yml) when that extri.yml
// exists, else <root>/extri.yml (+ intri.yml). std::nullopt when neither extri.yml exists.
struct GtCameraFiles {
  std::string extri, intri;  // intri may not exist
};
std::optional<GtCameraFiles> gt_camera_files(const DatasetSequence& seq, const std::string& camera);

// depths/<camera>/ when that is a folder, else depths/ (std::nullopt when neither is).
std::optional<std::string> gt_depth_root(const DatasetSequence& seq, const std::string& camera);

// The GT depth of one image (only .exr, as official): <stem>.exr, then the image's path
// below the image folder with .exr, then <stem>/<stem>.exr. std::nullopt when none exists.
std::optional<std::string> gt_depth_file(const std::string& depth_root, const std::string& image_dir,
                                         const std::string& image);

// Where the official inference caches sky masks and the evaluation reads them:
// <pred_root>/<seq>/sky_masks/<image folder name>__<image file name>.
std::string sky_mask_file(const std::string& pred_seq_dir, const std::string& image_dir, const std::string& image);

}  // namespace longstream::cli
