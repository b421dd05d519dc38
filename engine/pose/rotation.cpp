#include "engine/pose/rotation.hpp"

#include <cmath>

namespace longstream::pose {

template <typename T>
Mat3T<T> quat_to_mat(const QuatT<T>& q) {
  const T i = q.x, j = q.y, k = q.z, r = q.w;
  const T two_s = T(2) / (i * i + j * j + k * k + r * r);
  return {T(1) - two_s * (j * j + k * k), two_s * (i * j - k * r), two_s * (i * k + j * r),
          two_s * (i * j + k * r), T(1) - two_s * (i * i + k * k), two_s * (j * k - i * r),
          two_s * (i * k - j * r), two_s * (j * k + i * r), T(1) - two_s * (i * i + j * j)};
}

template <typename T>
QuatT<T> mat_to_quat(const Mat3T<T>& m) {
  const T m00 = m[0], m01 = m[1], m02 = m[2];
  const T m10 = m[3], m11 = m[4], m12 = m[5];
  const T m20 = m[6], m21 = m[7], m22 = m[8];
  const T sums[4] = {T(1) + m00 + m11 + m22, T(1) + m00 - m11 - m22, T(1) - m00 + m11 - m22,
                     T(1) - m00 - m11 + m22};
  T a[4];
  for (int n = 0; n < 4; ++n) a[n] = sums[n] > T(0) ? std::sqrt(sums[n]) : T(0);

  // Rows in (r, i, j, k) order; only the chosen one is needed.
  int best = 0;
  for (int n = 1; n < 4; ++n)
    if (a[n] > a[best]) best = n;
  T row[4];
  switch (best) {
    case 0: row[0] = a[0] * a[0]; row[1] = m21 - m12; row[2] = m02 - m20; row[3] = m10 - m01; break;
    case 1: row[0] = m21 - m12; row[1] = a[1] * a[1]; row[2] = m10 + m01; row[3] = m02 + m20; break;
    case 2: row[0] = m02 - m20; row[1] = m10 + m01; row[2] = a[2] * a[2]; row[3] = m12 + m21; break;
    default: row[0] = m10 - m01; row[1] = m20 + m02; row[2] = m21 + m12; row[3] = a[3] * a[3]; break;
  }
  const T denom = T(2) * (a[best] > T(0.1) ? a[best] : T(0.1));
  QuatT<T> q{row[1] / denom, row[2] / denom, row[3] / denom, row[0] / denom};
  if (q.w < T(0)) q = {-q.x, -q.y, -q.z, -q.w};
  return q;
}

template Mat3T<float> quat_to_mat(const QuatT<float>&);
template Mat3T<double> quat_to_mat(const QuatT<double>&);
template QuatT<float> mat_to_quat(const Mat3T<float>&);
template QuatT<double> mat_to_quat(const Mat3T<double>&);

}  // namespace longstream::pose
