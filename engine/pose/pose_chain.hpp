#pragma once
// Absolute w2c poses from the relative encodings along the reference chain
// (official compose_abs_from_rel, spec section 10.1), usable frame by frame:
//
//   PoseChain chain;
//   for each frame s in increasing order:
//     PoseEncoding abs = chain.add(rel_pose_enc[s], reference_of(s));
//
// Frame 0 keeps its own predicted (self-relative) pose, not the identity. For s >= 1:
// R_s = R_rel,s * R_ref, t_s = t_rel,s + R_rel,s * t_ref, fov_s = fov_rel,s (float32).
// The chain multiplies the un-re-encoded products; only the returned encoding goes
// through mat -> quat (so extrinsics_from_encoding(abs) gives mat -> quat -> mat).
#include <cstdint>
#include <span>
#include <vector>

#include "engine/pose/camera.hpp"

namespace longstream::pose {

class PoseChain {
 public:
  PoseChain() = default;
  // A chain continued from its saved state (checkpoints): per frame the composed
  // rotation, translation and encoding, as the accessors below return them. Throws
  // std::invalid_argument when the three differ in length.
  PoseChain(std::vector<Mat3> rotations, std::vector<Vec3> translations, std::vector<PoseEncoding> encodings);

  // Adds the next frame (index size()). `reference` is the global index of its
  // reference frame: ignored for frame 0, otherwise must be in [0, size()).
  // Throws std::invalid_argument otherwise.
  PoseEncoding add(const PoseEncoding& relative, int64_t reference);

  size_t size() const { return rotations_.size(); }
  const PoseEncoding& absolute(size_t frame) const { return encodings_.at(frame); }
  const std::vector<PoseEncoding>& absolutes() const { return encodings_; }
  const std::vector<Mat3>& rotations() const { return rotations_; }
  const std::vector<Vec3>& translations() const { return translations_; }

 private:
  std::vector<Mat3> rotations_;
  std::vector<Vec3> translations_;
  std::vector<PoseEncoding> encodings_;
};

// Whole-sequence form: relative encodings and global reference indices, one per frame.
std::vector<PoseEncoding> compose_absolute(std::span<const PoseEncoding> relative,
                                           std::span<const int64_t> references);

}  // namespace longstream::pose
