#include "io/writers/glb_file.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <tiny_gltf.h>

#include "io/formats/atomic_file.hpp"

namespace longstream::io {

namespace fs = std::filesystem;

namespace {

tinygltf::Value to_value(const nlohmann::json& j) {
  if (j.is_object()) {
    tinygltf::Value::Object o;
    for (auto it = j.begin(); it != j.end(); ++it) o[it.key()] = to_value(it.value());
    return tinygltf::Value(std::move(o));
  }
  if (j.is_array()) {
    tinygltf::Value::Array a;
    for (const auto& v : j) a.push_back(to_value(v));
    return tinygltf::Value(std::move(a));
  }
  if (j.is_boolean()) return tinygltf::Value(j.get<bool>());
  if (j.is_number_integer() && j.get<int64_t>() >= std::numeric_limits<int>::min() &&
      j.get<int64_t>() <= std::numeric_limits<int>::max())
    return tinygltf::Value(int(j.get<int64_t>()));
  if (j.is_number()) return tinygltf::Value(j.get<double>());
  if (j.is_string()) return tinygltf::Value(j.get<std::string>());
  return tinygltf::Value();
}

// Buffer 0, its views and accessors, appended piece by piece (each view 4-byte aligned,
// as glTF wants for vertex attributes).
class BinaryBuilder {
 public:
  explicit BinaryBuilder(tinygltf::Model& m) : m_(m) { m_.buffers.resize(1); }

  int view(const void* data, size_t bytes, int target) {
    auto& b = m_.buffers[0].data;
    b.resize((b.size() + 3) / 4 * 4, 0);
    if (b.size() + bytes > std::numeric_limits<uint32_t>::max() - 1024)
      throw std::runtime_error("more than 4 GiB of geometry, beyond what a .glb holds (use --max-points)");
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = b.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    b.insert(b.end(), p, p + bytes);
    m_.bufferViews.push_back(v);
    return int(m_.bufferViews.size() - 1);
  }

  int accessor(int view, int component, bool normalized, size_t count, int type, std::vector<double> min = {},
               std::vector<double> max = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = component;
    a.normalized = normalized;
    a.count = count;
    a.type = type;
    a.minValues = std::move(min);
    a.maxValues = std::move(max);
    m_.accessors.push_back(a);
    return int(m_.accessors.size() - 1);
  }

  // POSITION with the min/max glTF requires (exact float values).
  int positions(std::span<const float> xyz) {
    std::vector<double> lo(3, std::numeric_limits<double>::infinity()), hi(3, -std::numeric_limits<double>::infinity());
    for (size_t i = 0; i < xyz.size(); ++i) {
      if (!std::isfinite(xyz[i])) throw std::runtime_error("a point coordinate is not finite");
      lo[i % 3] = std::min(lo[i % 3], double(xyz[i]));
      hi[i % 3] = std::max(hi[i % 3], double(xyz[i]));
    }
    const int v = view(xyz.data(), xyz.size_bytes(), TINYGLTF_TARGET_ARRAY_BUFFER);
    return accessor(v, TINYGLTF_COMPONENT_TYPE_FLOAT, false, xyz.size() / 3, TINYGLTF_TYPE_VEC3, lo, hi);
  }

  // COLOR_0 as RGBA bytes: a tight RGB element (3 bytes) would break glTF's 4-byte
  // alignment of vertex attributes.
  int colours(std::span<const uint8_t> rgb) {
    std::vector<uint8_t> rgba(rgb.size() / 3 * 4);
    for (size_t i = 0; i < rgb.size() / 3; ++i) {
      std::memcpy(&rgba[4 * i], &rgb[3 * i], 3);
      rgba[4 * i + 3] = 255;
    }
    const int v = view(rgba.data(), rgba.size(), TINYGLTF_TARGET_ARRAY_BUFFER);
    return accessor(v, TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, true, rgb.size() / 3, TINYGLTF_TYPE_VEC4);
  }

 private:
  tinygltf::Model& m_;
};

int add_mesh_node(tinygltf::Model& m, const std::string& name, tinygltf::Primitive primitive) {
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(std::move(primitive));
  m.meshes.push_back(std::move(mesh));
  tinygltf::Node node;
  node.name = name;
  node.mesh = int(m.meshes.size() - 1);
  m.nodes.push_back(std::move(node));
  return int(m.nodes.size() - 1);
}

tinygltf::Model build_model(const GlbContent& c) {
  if (c.xyz.size() % 3 || c.rgb.size() != c.xyz.size())
    throw std::invalid_argument("GLB content: xyz and rgb must both hold 3 values per point");
  if (c.xyz.empty() && c.cameras.empty()) throw std::invalid_argument("GLB content: no points and no cameras");
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "longstream-vk (longstream export --glb)";
  m.asset.extras = to_value(c.extras);
  m.extensionsUsed = {"KHR_materials_unlit"};

  tinygltf::Material mat;
  mat.name = "vertex_colours";
  mat.pbrMetallicRoughness.baseColorFactor = {1, 1, 1, 1};
  mat.pbrMetallicRoughness.metallicFactor = 0;
  mat.pbrMetallicRoughness.roughnessFactor = 1;
  mat.doubleSided = true;
  mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object());
  m.materials.push_back(mat);

  tinygltf::Node world;
  world.name = "world";
  // OpenCV world (x right, y down, z forward) -> glTF (y up, looking along -z): a half
  // turn about x, so the first camera looks down glTF's -z with +y up, as a glTF camera.
  world.matrix = {1, 0, 0, 0, 0, -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1};
  m.nodes.push_back(world);

  BinaryBuilder bin(m);
  std::vector<int> children;
  if (!c.xyz.empty()) {
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_POINTS;
    p.material = 0;
    p.attributes["POSITION"] = bin.positions(c.xyz);
    p.attributes["COLOR_0"] = bin.colours(c.rgb);
    children.push_back(add_mesh_node(m, "points", std::move(p)));
  }
  for (const auto& cam : c.cameras) {
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.material = 0;
    p.attributes["POSITION"] = bin.positions(cam.mesh.positions);
    std::vector<uint8_t> rgb(cam.mesh.vertex_count() * 3);
    for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = cam.rgb[i % 3];
    p.attributes["COLOR_0"] = bin.colours(rgb);
    const int iv = bin.view(cam.mesh.indices.data(), cam.mesh.indices.size() * sizeof(uint32_t),
                            TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    p.indices = bin.accessor(iv, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, false, cam.mesh.indices.size(),
                             TINYGLTF_TYPE_SCALAR);
    children.push_back(add_mesh_node(m, cam.name, std::move(p)));
  }
  m.nodes[0].children = children;
  tinygltf::Scene scene;
  scene.name = "longstream";
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  return m;
}

}  // namespace

void check_glb_path(const std::string& path, bool overwrite) {
  std::error_code ec;
  const fs::path p(path);
  if (p.filename().empty()) throw std::runtime_error("--glb " + path + ": needs a file name");
  if (fs::is_directory(p, ec)) throw std::runtime_error("--glb " + path + ": is a folder");
  if (fs::exists(p, ec) && !overwrite)
    throw std::runtime_error("--glb " + path + ": exists (use --overwrite to replace it)");
  const fs::path parent = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) throw std::runtime_error("--glb " + path + ": no folder " + parent.string());
}

void write_glb(const std::string& path, const GlbContent& content, bool overwrite) {
  check_glb_path(path, overwrite);
  const tinygltf::Model model = build_model(content);
  AtomicFile file(path);
  tinygltf::TinyGLTF gltf;
  const bool serialised = gltf.WriteGltfSceneToStream(&model, file.stream(), false, true);
  file.check();  // a write error names its cause
  if (!serialised) throw std::runtime_error("--glb " + path + ": tinygltf could not serialise the scene");
  file.commit();
}

}  // namespace longstream::io
