#include "engine/pose/pose_chain.hpp"

#include <stdexcept>
#include <string>
#include <utility>

namespace longstream::pose {

PoseChain::PoseChain(std::vector<Mat3> rotations, std::vector<Vec3> translations, std::vector<PoseEncoding> encodings)
    : rotations_(std::move(rotations)), translations_(std::move(translations)), encodings_(std::move(encodings)) {
  if (rotations_.size() != translations_.size() || rotations_.size() != encodings_.size())
    throw std::invalid_argument("pose chain: " + std::to_string(rotations_.size()) + " rotations, " +
                                std::to_string(translations_.size()) + " translations and " +
                                std::to_string(encodings_.size()) + " encodings");
}

PoseEncoding PoseChain::add(const PoseEncoding& rel, int64_t reference) {
  const int64_t s = static_cast<int64_t>(size());
  const Mat3 rel_R = quat_to_mat(Quat{rel[3], rel[4], rel[5], rel[6]});
  const Vec3 rel_t{rel[0], rel[1], rel[2]};
  Mat3 R = rel_R;
  Vec3 t = rel_t;
  if (s > 0) {
    if (reference < 0 || reference >= s)
      throw std::invalid_argument("frame " + std::to_string(s) + " references frame " +
                                  std::to_string(reference) + ", which is not an earlier frame");
    R = matmul3(rel_R, rotations_[reference]);
    const Vec3 rt = matvec3(rel_R, translations_[reference]);
    t = {rel_t[0] + rt[0], rel_t[1] + rt[1], rel_t[2] + rt[2]};
  }
  rotations_.push_back(R);
  translations_.push_back(t);
  const Quat q = mat_to_quat(R);
  encodings_.push_back({t[0], t[1], t[2], q.x, q.y, q.z, q.w, rel[7], rel[8]});
  return encodings_.back();
}

std::vector<PoseEncoding> compose_absolute(std::span<const PoseEncoding> relative,
                                           std::span<const int64_t> references) {
  if (relative.size() != references.size())
    throw std::invalid_argument("compose_absolute: " + std::to_string(relative.size()) +
                                " encodings but " + std::to_string(references.size()) +
                                " reference indices");
  PoseChain chain;
  for (size_t s = 0; s < relative.size(); ++s) chain.add(relative[s], references[s]);
  return chain.absolutes();
}

}  // namespace longstream::pose
