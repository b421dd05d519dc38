#include "io/formats/camera_frustum.hpp"

#include <cmath>
#include <stdexcept>

namespace longstream::io {

namespace {

using V = pose::Vec3d;

V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V add_scaled(const V& a, const V& b, double s) { return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]}; }
V cross(const V& a, const V& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V normalized(const V& a) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  return {a[0] / n, a[1] / n, a[2] / n};
}

// One edge a -> b as a triangular prism of radius r: vertices a_k, b_k for k = 0..2
// around the edge, two triangles per side.
void add_edge(TriangleMesh& mesh, const V& a, const V& b, double r) {
  const V d = normalized(sub(b, a));
  // Any vector not parallel to d gives the prism's cross-section plane.
  const V helper = std::fabs(d[0]) < 0.9 ? V{1, 0, 0} : V{0, 1, 0};
  const V u = normalized(cross(d, helper)), w = cross(d, u);
  const uint32_t base = uint32_t(mesh.vertex_count());
  for (const V& end : {a, b})
    for (int k = 0; k < 3; ++k) {
      const double angle = 2.0 * M_PI * k / 3.0;
      const V p = add_scaled(add_scaled(end, u, r * std::cos(angle)), w, r * std::sin(angle));
      for (double c : p) mesh.positions.push_back(float(c));
    }
  for (uint32_t k = 0; k < 3; ++k) {
    const uint32_t a0 = base + k, a1 = base + (k + 1) % 3, b0 = a0 + 3, b1 = a1 + 3;
    mesh.indices.insert(mesh.indices.end(), {a0, b0, b1, a0, b1, a1});
  }
}

}  // namespace

std::array<pose::Vec3d, 5> frustum_corners(const pose::CameraW2C& w2c, const pose::Intrinsics& K, int width,
                                           int height, double size) {
  if (!(size > 0) || !std::isfinite(size)) throw std::invalid_argument("camera frustum size must be > 0");
  if (width <= 0 || height <= 0 || !(K.fx > 0) || !(K.fy > 0))
    throw std::invalid_argument("camera frustum needs a positive image size and focal lengths");
  const auto c2w = pose::camera_to_world(w2c);
  std::array<V, 5> out;
  out[0] = c2w.position;
  const double us[4] = {-0.5, width - 0.5, width - 0.5, -0.5}, vs[4] = {-0.5, -0.5, height - 0.5, height - 0.5};
  for (int i = 0; i < 4; ++i) {
    const V cam = {(us[i] - K.cx) / K.fx * size, (vs[i] - K.cy) / K.fy * size, size};
    const V rotated = pose::matvec3(c2w.R, cam);
    out[size_t(i) + 1] = {rotated[0] + c2w.position[0], rotated[1] + c2w.position[1], rotated[2] + c2w.position[2]};
  }
  return out;
}

TriangleMesh camera_frustum_mesh(const pose::CameraW2C& w2c, const pose::Intrinsics& K, int width, int height,
                                 double size) {
  const auto c = frustum_corners(w2c, K, width, height, size);
  TriangleMesh mesh;
  mesh.positions.reserve(kFrustumVertices * 3);
  mesh.indices.reserve(kFrustumTriangles * 3);
  const double r = size * kFrustumEdgeRadius;
  for (int i = 1; i <= 4; ++i) add_edge(mesh, c[0], c[size_t(i)], r);
  for (int i = 1; i <= 4; ++i) add_edge(mesh, c[size_t(i)], c[size_t(i % 4 + 1)], r);
  return mesh;
}

}  // namespace longstream::io
