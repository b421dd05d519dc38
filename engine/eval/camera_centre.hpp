#pragma once
// Camera centre of a world->camera pose [R | t] as the translation of the true inverse
// of the 4x4 matrix, -R^-1 t (the official evaluation's np.linalg.inv), not -R^T t: a
// float32-rounded R is not exactly orthonormal, and the ATE notices (README of
// ../shared/golden/eval_dataset, section 4.3).
#include <array>
#include <optional>

#include "engine/eval/svd3.hpp"

namespace longstream::eval {

// std::nullopt when R is singular (or not finite).
std::optional<std::array<double, 3>> camera_centre_true_inverse(const Mat3d& R, const std::array<double, 3>& t);

}  // namespace longstream::eval
