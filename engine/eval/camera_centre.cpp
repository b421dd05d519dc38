#include "engine/eval/camera_centre.hpp"

#include <cmath>

namespace longstream::eval {

std::optional<std::array<double, 3>> camera_centre_true_inverse(const Mat3d& R, const std::array<double, 3>& t) {
  // Gaussian elimination with partial pivoting on R c = -t (what LAPACK's LU does).
  double a[3][4];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[r][c] = R[3 * r + c];
    a[r][3] = -t[r];
  }
  for (int col = 0; col < 3; ++col) {
    int piv = col;
    for (int r = col + 1; r < 3; ++r)
      if (std::fabs(a[r][col]) > std::fabs(a[piv][col])) piv = r;
    if (!(std::fabs(a[piv][col]) > 0) || !std::isfinite(a[piv][col])) return std::nullopt;
    if (piv != col)
      for (int c = 0; c < 4; ++c) std::swap(a[piv][c], a[col][c]);
    for (int r = col + 1; r < 3; ++r) {
      const double f = a[r][col] / a[col][col];
      for (int c = col; c < 4; ++c) a[r][c] -= f * a[col][c];
    }
  }
  std::array<double, 3> x{};
  for (int r = 2; r >= 0; --r) {
    double s = a[r][3];
    for (int c = r + 1; c < 3; ++c) s -= a[r][c] * x[size_t(c)];
    x[size_t(r)] = s / a[r][r];
  }
  for (double v : x)
    if (!std::isfinite(v)) return std::nullopt;
  return x;
}

}  // namespace longstream::eval
