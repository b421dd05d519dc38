#pragma once
// Quaternion <-> rotation matrix, exactly as the official rotation utilities
// (spec section 10.2 / 10.3). Quaternions are scalar-last (x, y, z, w), Hamilton.
// Matrices are row-major 3x3. Instantiated for float (the model path, float32 like
// the official code) and double (evaluation, trajectory export).
#include <array>

namespace longstream::pose {

template <typename T>
struct QuatT {
  T x = 0, y = 0, z = 0, w = 1;
};

template <typename T>
using Mat3T = std::array<T, 9>;  // row-major: m[3 * row + col]

using Quat = QuatT<float>;
using Mat3 = Mat3T<float>;

// R from q with nu = 2 / |q|^2 (q need not be normalised).
template <typename T>
Mat3T<T> quat_to_mat(const QuatT<T>& q);

// The official candidate-row algorithm: a_k = sqrt(max(0, .)) of the four trace
// combinations, rows divided by 2 * max(a_k, 0.1), the row of the largest a_k (first on
// ties) is taken, then standardised so that w >= 0.
template <typename T>
QuatT<T> mat_to_quat(const Mat3T<T>& m);

template <typename T>
Mat3T<T> identity3() {
  return {T(1), T(0), T(0), T(0), T(1), T(0), T(0), T(0), T(1)};
}

template <typename T>
Mat3T<T> matmul3(const Mat3T<T>& a, const Mat3T<T>& b) {
  Mat3T<T> c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[3 * i + j] = a[3 * i + 0] * b[0 + j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  return c;
}

template <typename T>
Mat3T<T> transpose3(const Mat3T<T>& a) {
  return {a[0], a[3], a[6], a[1], a[4], a[7], a[2], a[5], a[8]};
}

template <typename T>
std::array<T, 3> matvec3(const Mat3T<T>& a, const std::array<T, 3>& v) {
  return {a[0] * v[0] + a[1] * v[1] + a[2] * v[2], a[3] * v[0] + a[4] * v[1] + a[5] * v[2],
          a[6] * v[0] + a[7] * v[1] + a[8] * v[2]};
}

}  // namespace longstream::pose
