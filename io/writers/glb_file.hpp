#pragma once
// A point cloud and camera meshes as one binary glTF 2.0 file (.glb), through Debian's
// tinygltf, readable by three.js's GLTFLoader and Blender's importer:
//
//   scene 0 -> node "world" (matrix diag(1, -1, -1, 1): OpenCV axes -> glTF's Y-up)
//                ├─ node "points"          mesh: one POINTS primitive, POSITION (float VEC3,
//                │                         the run's world coordinates as they are) and
//                │                         COLOR_0 (RGBA unsigned bytes, normalized, A = 255)
//                └─ node "camera_%06d" ... mesh: one TRIANGLES primitive per frame (the frustum
//                                          wireframe, camera_frustum.hpp), POSITION, COLOR_0, indices
// One material, unlit (KHR_materials_unlit), double-sided, white: the vertex colours show
// as they are. `extras` goes into asset.extras (what was exported, and how).
//
// The file is written under a temporary name in its folder and renamed when complete, so
// a failed write leaves nothing behind; an existing file is replaced only with `overwrite`.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/formats/camera_frustum.hpp"

namespace longstream::io {

struct GlbCameraMesh {
  std::string name;            // node and mesh name
  TriangleMesh mesh;
  std::array<uint8_t, 3> rgb;  // the mesh's colour
};

struct GlbContent {
  std::span<const float> xyz;    // N*3 (N may be 0 when there are cameras)
  std::span<const uint8_t> rgb;  // N*3
  std::vector<GlbCameraMesh> cameras;
  nlohmann::json extras = nlohmann::json::object();
};

// Refusals that need no content: `path` is a folder, or exists without `overwrite`, or
// its folder does not exist. For a check before any work.
void check_glb_path(const std::string& path, bool overwrite);

// Writes the file (check_glb_path first), whole or not at all (atomic_file.hpp); errors
// name the path (a failed write is a WriteFailed).
void write_glb(const std::string& path, const GlbContent& content, bool overwrite);

}  // namespace longstream::io
