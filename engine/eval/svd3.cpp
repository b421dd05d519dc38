#include "engine/eval/svd3.hpp"

#include <algorithm>
#include <cmath>

namespace longstream::eval {

namespace {

// Column j of a row-major 3x3 matrix.
double& at(Mat3d& m, int row, int col) { return m[3 * row + col]; }

double column_dot(const Mat3d& m, int p, int q) {
  return m[p] * m[q] + m[3 + p] * m[3 + q] + m[6 + p] * m[6 + q];
}

void rotate_columns(Mat3d& m, int p, int q, double c, double s) {
  for (int r = 0; r < 3; ++r) {
    const double a = at(m, r, p), b = at(m, r, q);
    at(m, r, p) = c * a - s * b;
    at(m, r, q) = s * a + c * b;
  }
}

std::array<double, 3> cross(const std::array<double, 3>& a, const std::array<double, 3>& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double norm(const std::array<double, 3>& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// A unit vector orthogonal to unit vector a.
std::array<double, 3> any_orthogonal(const std::array<double, 3>& a) {
  // Cross with the axis least aligned with a.
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(a[i]) < std::fabs(a[k])) k = i;
  std::array<double, 3> e{0, 0, 0};
  e[k] = 1;
  auto c = cross(a, e);
  const double n = norm(c);
  return {c[0] / n, c[1] / n, c[2] / n};
}

}  // namespace

double det3(const Mat3d& a) {
  return a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) +
         a[2] * (a[3] * a[7] - a[4] * a[6]);
}

Svd3 svd3(const Mat3d& A) {
  Mat3d B = A;
  Mat3d V{1, 0, 0, 0, 1, 0, 0, 0, 1};
  // Orthogonalise the columns of B; B = A V then has columns sigma_j u_j.
  for (int sweep = 0; sweep < 64; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        const double alpha = column_dot(B, p, p), beta = column_dot(B, q, q);
        const double gamma = column_dot(B, p, q);
        if (gamma == 0.0 || std::fabs(gamma) <= 1e-15 * std::sqrt(alpha * beta)) continue;
        rotated = true;
        const double zeta = (beta - alpha) / (2.0 * gamma);
        const double t = std::copysign(1.0, zeta) / (std::fabs(zeta) + std::sqrt(1.0 + zeta * zeta));
        const double c = 1.0 / std::sqrt(1.0 + t * t);
        const double s = c * t;
        rotate_columns(B, p, q, c, s);
        rotate_columns(V, p, q, c, s);
      }
    }
    if (!rotated) break;
  }

  std::array<double, 3> sigma;
  for (int j = 0; j < 3; ++j) sigma[j] = std::sqrt(column_dot(B, j, j));
  std::array<int, 3> order{0, 1, 2};
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return sigma[a] > sigma[b]; });

  Svd3 out;
  std::array<std::array<double, 3>, 3> u{};
  const double tiny = sigma[order[0]] * 1e-14;
  int rank = 0;
  for (int k = 0; k < 3; ++k) {
    const int j = order[k];
    out.S[k] = sigma[j];
    for (int r = 0; r < 3; ++r) out.V[3 * r + k] = V[3 * r + j];
    if (sigma[j] > tiny && sigma[j] > 0) {
      for (int r = 0; r < 3; ++r) u[k][r] = B[3 * r + j] / sigma[j];
      ++rank;
    }
  }
  // Complete U for (numerically) zero singular values.
  if (rank == 0) u[0] = {1, 0, 0};
  if (rank <= 1) u[1] = any_orthogonal(u[0]);
  if (rank <= 2) {
    auto c = cross(u[0], u[1]);
    const double n = norm(c);
    u[2] = {c[0] / n, c[1] / n, c[2] / n};
  }
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < 3; ++r) out.U[3 * r + k] = u[k][r];
  return out;
}

}  // namespace longstream::eval
