#pragma once
// Umeyama Sim(3) / SE(3) alignment of point sets in float64 (spec section 11.2;
// official similarity_align): dst ~ scale * R * src + t.
#include <array>
#include <span>
#include <vector>

#include "engine/eval/svd3.hpp"

namespace longstream::eval {

using Vec3d = std::array<double, 3>;

struct Similarity {
  double scale = 1;
  Mat3d R{1, 0, 0, 0, 1, 0, 0, 0, 1};
  Vec3d t{0, 0, 0};
  Vec3d apply(const Vec3d& p) const;  // scale * R * p + t
};

// Sigma = (1/N) sum (d - mu_d)(s - mu_s)^T = U D V^T; S = diag(1, 1, -1) if
// det(U V^T) < 0; R = U S V^T; scale = tr(D S) / max(var_src, 1e-12) (or 1 without
// scale); t = mu_d - scale R mu_s. Fewer than 3 pairs give the identity, as official.
// Throws std::invalid_argument when the sizes differ.
Similarity align_umeyama(std::span<const Vec3d> src, std::span<const Vec3d> dst, bool with_scale);

}  // namespace longstream::eval
