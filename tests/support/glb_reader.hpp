#pragma once
// A .glb written by `longstream export --glb`, read back with tinygltf (Debian's
// libtinygltf-dev) into plain arrays: the points node's positions and colours, and each
// camera node's positions and index count (docs/outputs.md, "GLB export").
#include <gtest/gtest.h>
#include <tiny_gltf.h>

#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace longstream::testing {

template <class T>
inline std::vector<T> accessor_values(const tinygltf::Model& m, int index) {
  const auto& a = m.accessors.at(size_t(index));
  const auto& v = m.bufferViews.at(size_t(a.bufferView));
  const auto& b = m.buffers.at(size_t(v.buffer));
  const size_t comps = size_t(tinygltf::GetNumComponentsInType(uint32_t(a.type)));
  const size_t stride = size_t(a.ByteStride(v));
  std::vector<T> out(a.count * comps);
  for (size_t i = 0; i < a.count; ++i)
    std::memcpy(&out[i * comps], b.data.data() + v.byteOffset + a.byteOffset + i * stride, comps * sizeof(T));
  return out;
}

struct Glb {
  tinygltf::Model model;
  std::vector<float> xyz;    // the points node's POSITION
  std::vector<uint8_t> rgb;  // its COLOR_0 without alpha
  std::vector<std::string> cameras;                    // camera node names, in order
  std::vector<std::vector<float>> camera_positions;    // their POSITION
  std::vector<size_t> camera_indices;                  // their index counts
  nlohmann::json extras;                               // asset.extras.longstream
};

inline nlohmann::json to_json(const tinygltf::Value& v) {
  if (v.IsObject()) {
    nlohmann::json j = nlohmann::json::object();
    for (const auto& k : v.Keys()) j[k] = to_json(v.Get(k));
    return j;
  }
  if (v.IsArray()) {
    nlohmann::json j = nlohmann::json::array();
    for (size_t i = 0; i < v.ArrayLen(); ++i) j.push_back(to_json(v.Get(int(i))));
    return j;
  }
  if (v.IsBool()) return v.Get<bool>();
  if (v.IsInt()) return v.Get<int>();
  if (v.IsNumber()) return v.GetNumberAsDouble();
  if (v.IsString()) return v.Get<std::string>();
  return nullptr;
}

inline Glb read_glb(const std::string& path) {
  Glb g;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  EXPECT_TRUE(loader.LoadBinaryFromFile(&g.model, &err, &warn, path)) << err;
  EXPECT_EQ(warn, "");
  const auto& m = g.model;
  g.extras = to_json(m.asset.extras)["longstream"];
  if (m.nodes.empty()) return g;
  for (int child : m.nodes[0].children) {
    const auto& node = m.nodes.at(size_t(child));
    const auto& prim = m.meshes.at(size_t(node.mesh)).primitives.at(0);
    if (node.name == "points") {
      g.xyz = accessor_values<float>(m, prim.attributes.at("POSITION"));
      const auto rgba = accessor_values<uint8_t>(m, prim.attributes.at("COLOR_0"));
      for (size_t i = 0; i < rgba.size(); i += 4) {
        g.rgb.insert(g.rgb.end(), &rgba[i], &rgba[i] + 3);
        EXPECT_EQ(rgba[i + 3], 255);
      }
    } else {
      g.cameras.push_back(node.name);
      g.camera_positions.push_back(accessor_values<float>(m, prim.attributes.at("POSITION")));
      g.camera_indices.push_back(m.accessors.at(size_t(prim.indices)).count);
    }
  }
  return g;
}

}  // namespace longstream::testing
