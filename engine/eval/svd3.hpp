#pragma once
// Singular value decomposition of a 3x3 float64 matrix by one-sided (Hestenes)
// Jacobi rotations: accurate to float64 rounding, also for rank-deficient input.
#include <array>

namespace longstream::eval {

using Mat3d = std::array<double, 9>;  // row-major

struct Svd3 {
  Mat3d U{};                     // orthogonal (det may be -1)
  std::array<double, 3> S{};     // singular values, descending, >= 0
  Mat3d V{};                     // orthogonal; A = U * diag(S) * V^T
};

Svd3 svd3(const Mat3d& A);

double det3(const Mat3d& A);

}  // namespace longstream::eval
