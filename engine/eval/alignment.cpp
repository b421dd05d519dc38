#include "engine/eval/alignment.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace longstream::eval {

Vec3d Similarity::apply(const Vec3d& p) const {
  Vec3d out;
  for (int i = 0; i < 3; ++i)
    out[i] = scale * (R[3 * i] * p[0] + R[3 * i + 1] * p[1] + R[3 * i + 2] * p[2]) + t[i];
  return out;
}

Similarity align_umeyama(std::span<const Vec3d> src, std::span<const Vec3d> dst, bool with_scale) {
  if (src.size() != dst.size())
    throw std::invalid_argument("alignment needs matching point sets, got " + std::to_string(src.size()) +
                                " and " + std::to_string(dst.size()) + " points");
  Similarity out;
  const size_t n = src.size();
  if (n < 3) return out;

  Vec3d mu_s{0, 0, 0}, mu_d{0, 0, 0};
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) {
      mu_s[k] += src[i][k];
      mu_d[k] += dst[i][k];
    }
  for (int k = 0; k < 3; ++k) {
    mu_s[k] /= double(n);
    mu_d[k] /= double(n);
  }
  Mat3d cov{};
  double var = 0;
  for (size_t i = 0; i < n; ++i) {
    Vec3d s, d;
    for (int k = 0; k < 3; ++k) {
      s[k] = src[i][k] - mu_s[k];
      d[k] = dst[i][k] - mu_d[k];
    }
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov[3 * r + c] += d[r] * s[c];
    var += s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
  }
  for (double& v : cov) v /= double(n);
  var /= double(n);

  const Svd3 svd = svd3(cov);
  Mat3d uvt{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) uvt[3 * r + c] += svd.U[3 * r + k] * svd.V[3 * c + k];
  const double sign = det3(uvt) < 0 ? -1.0 : 1.0;
  const double diag[3] = {1.0, 1.0, sign};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      double v = 0;
      for (int k = 0; k < 3; ++k) v += svd.U[3 * r + k] * diag[k] * svd.V[3 * c + k];
      out.R[3 * r + c] = v;
    }
  out.scale = with_scale ? (svd.S[0] + svd.S[1] + sign * svd.S[2]) / std::max(var, 1e-12) : 1.0;
  for (int i = 0; i < 3; ++i)
    out.t[i] = mu_d[i] - out.scale * (out.R[3 * i] * mu_s[0] + out.R[3 * i + 1] * mu_s[1] +
                                      out.R[3 * i + 2] * mu_s[2]);
  return out;
}

}  // namespace longstream::eval
