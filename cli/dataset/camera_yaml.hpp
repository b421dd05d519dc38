#pragma once
// Ground-truth cameras from OpenCV FileStorage YAML (EasyVolcap's extri.yml / intri.yml,
// as the official evaluation reads them): `names`, then per name Rot_<name> (3x3) and
// T_<name> (3x1), world -> camera, and K_<name> (3x3) from intri.yml. R_ (Rodrigues),
// H_, W_, D_ are not read. Strict: every name must be a YAML string (an unquoted 000000
// would silently be ""), every listed matrix must exist with finite values of its shape.
#include <map>
#include <optional>
#include <string>

#include "engine/eval/svd3.hpp"

namespace longstream::cli {

struct GtCamera {
  eval::Mat3d R{};                // world -> camera rotation as stored
  std::array<double, 3> t{};
  std::optional<eval::Mat3d> K;   // absent when there is no intri.yml
};

// Throws DatasetError naming the file and key.
std::map<std::string, GtCamera> read_gt_cameras(const std::string& extri_path, const std::string& intri_path);

}  // namespace longstream::cli
