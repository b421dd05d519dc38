#pragma once
// A camera drawn as the wireframe of its viewing pyramid: apex at the camera centre, the
// image rectangle (pixel edges, OpenCV convention) at depth `size` along the optical
// axis. Each of the 8 edges is a thin triangular prism, so it shows as a line from every
// side in any mesh viewer (three.js, Blender), which glTF LINES would not in Blender's
// renders. World coordinates, computed in float64 from the float32 pose.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/pose/camera.hpp"

namespace longstream::io {

struct TriangleMesh {
  std::vector<float> positions;   // V*3
  std::vector<uint32_t> indices;  // T*3, into positions
  size_t vertex_count() const { return positions.size() / 3; }
};

// The pyramid's 5 corners in world coordinates: apex, then the image corners at
// (u, v) = (-0.5, -0.5), (W - 0.5, -0.5), (W - 0.5, H - 0.5), (-0.5, H - 0.5).
std::array<pose::Vec3d, 5> frustum_corners(const pose::CameraW2C& w2c, const pose::Intrinsics& K, int width,
                                           int height, double size);

// The wireframe mesh: 8 edges (4 from the apex, 4 around the image), each a prism of
// radius `size` * kFrustumEdgeRadius: 6 vertices and 6 triangles, 48 and 48 in all.
constexpr double kFrustumEdgeRadius = 0.02;
constexpr size_t kFrustumVertices = 48, kFrustumTriangles = 48;
TriangleMesh camera_frustum_mesh(const pose::CameraW2C& w2c, const pose::Intrinsics& K, int width, int height,
                                 double size);

}  // namespace longstream::io
