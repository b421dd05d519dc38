// The weight manifest against the official key list (released) and the golden tiny
// weights, and the strict WeightSet binding with its errors, warning and summary.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "engine/weights/safetensors.hpp"
#include "engine/weights/weight_manifest.hpp"
#include "engine/weights/weight_set.hpp"
#include "tests/support/golden.hpp"

namespace longstream::weights {
namespace {

using longstream::testing::golden_file;
using longstream::testing::golden_path;

struct KeyLine {
  std::string name, dtype;
  std::vector<int64_t> shape;
};

std::vector<KeyLine> official_keys(int64_t& total) {
  std::ifstream in(golden_path("official_keys.txt"));
  std::vector<KeyLine> keys;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    KeyLine k;
    std::string shape;
    s >> k.name >> k.dtype;
    if (k.name == "total_parameters") {
      total = std::stoll(k.dtype);
      continue;
    }
    s >> shape;
    std::istringstream dims(shape);
    for (std::string d; std::getline(dims, d, ',');) k.shape.push_back(std::stoll(d));
    keys.push_back(k);
  }
  return keys;
}

std::string shape_text(const std::vector<int64_t>& s) {
  std::string out;
  for (auto d : s) out += std::to_string(d) + ",";
  return out;
}

TEST(WeightsManifest, ReleasedEqualsOfficialKeys) {
  int64_t total = 0;
  const auto keys = official_keys(total);
  const auto manifest = weight_manifest(ModelConfig::released());
  ASSERT_EQ(keys.size(), 1412u);
  ASSERT_EQ(manifest.size(), keys.size());
  for (size_t i = 0; i < keys.size(); ++i) {
    EXPECT_EQ(manifest[i].name, keys[i].name) << "position " << i;
    EXPECT_EQ(shape_text(manifest[i].shape), shape_text(keys[i].shape)) << keys[i].name;
    EXPECT_EQ(keys[i].dtype, "float32");
  }
  EXPECT_EQ(total, 1191159833);
  EXPECT_EQ(parameter_count(manifest), 1191159833);
  EXPECT_EQ(parameter_count(manifest), ModelConfig::released().num_parameters);

  std::vector<std::string> unused;
  int64_t unused_params = 0;
  for (const auto& w : manifest)
    if (!w.used) {
      unused.push_back(w.name);
      unused_params += w.numel();
    }
  EXPECT_EQ(unused, (std::vector<std::string>{"longstream.aggregator.camera_token", "longstream.aggregator.register_token",
                                              "longstream.aggregator.patch_embed.mask_token"}));
  EXPECT_EQ(unused_params, 11264);  // spec section 12.2
}

TEST(WeightsManifest, TinyMatchesGoldenWeights) {
  const SafetensorsFile& f = golden_file("tiny_weights.safetensors");
  const ModelConfig cfg = config_from_weights(f);
  const auto manifest = weight_manifest(cfg);
  ASSERT_EQ(manifest.size(), f.tensors().size());
  ASSERT_EQ(manifest.size(), 1104u);
  for (size_t i = 0; i < manifest.size(); ++i) {
    EXPECT_EQ(manifest[i].name, f.tensors()[i].name) << i;
    EXPECT_EQ(manifest[i].shape, f.tensors()[i].shape) << manifest[i].name;
  }
  EXPECT_EQ(parameter_count(manifest), 4079673);
}

TEST(WeightsManifest, KindsFollowTheModules) {
  const auto manifest = weight_manifest(ModelConfig::released());
  auto kind_of = [&](const std::string& name) {
    for (const auto& w : manifest)
      if (w.name == name) return w.kind;
    ADD_FAILURE() << name;
    return WeightKind::Token;
  };
  EXPECT_EQ(kind_of("longstream.point_head.resize_layers.0.weight"), WeightKind::ConvTranspose);
  EXPECT_EQ(kind_of("longstream.point_head.resize_layers.3.weight"), WeightKind::Conv);
  EXPECT_EQ(kind_of("longstream.aggregator.frame_blocks.3.attn.q_norm.weight"), WeightKind::LayerNormWeight);
  EXPECT_EQ(kind_of("longstream.aggregator.global_blocks.0.ls2.gamma"), WeightKind::LayerScale);
  EXPECT_EQ(kind_of("longstream.scale_head.2.weight"), WeightKind::Linear);
  EXPECT_EQ(kind_of("longstream.rel_pose_head.empty_pose_tokens"), WeightKind::Token);
  EXPECT_EQ(kind_of("longstream.depth_head.scratch.output_conv2.2.bias"), WeightKind::Bias);
}

TEST(WeightsManifest, RefusesUnsupportedConfigs) {
  ModelConfig c = ModelConfig::released();
  c.enable_camera_head = true;
  EXPECT_THROW(weight_manifest(c), ConfigError);
}

// --- WeightSet -----------------------------------------------------------------------

// An image of the tiny weights with edits applied to the list of (name, shape).
struct Edited {
  std::string bytes;
  SafetensorsFile open() const {
    return SafetensorsFile::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "edited.safetensors");
  }
};

template <typename Edit>
Edited edited_tiny(Edit edit, bool keep_config = true) {
  const SafetensorsFile& f = golden_file("tiny_weights.safetensors");
  SafetensorsWriter w;
  for (const auto& t : f.tensors()) {
    std::string name = t.name;
    std::vector<int64_t> shape = t.shape;
    DType dtype = t.dtype;
    if (!edit(name, shape, dtype)) continue;
    size_t n = dtype_size(dtype);
    for (auto d : shape) n *= static_cast<size_t>(d);
    std::vector<uint8_t> zeros(n, 0);
    w.add(name, dtype, shape, zeros.data(), n);
  }
  if (keep_config) w.set_metadata("config", f.metadata().at("config"));
  const std::string dir = longstream::testing::temp_dir("weightset");
  w.write(dir + "/w.safetensors", true);
  std::ifstream in(dir + "/w.safetensors", std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return {s.str()};
}

std::string bind_error(const SafetensorsFile& f) {
  try {
    WeightSet::bind(f);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(WeightsWeightSet, BindsGoldenTinyWeights) {
  const SafetensorsFile& f = golden_file("tiny_weights.safetensors");
  WeightSet set = WeightSet::bind(f);
  EXPECT_EQ(set.summary().tensors, 1104u);
  EXPECT_EQ(set.summary().parameters, 4079673);
  EXPECT_EQ(set.summary().bytes, 4079673u * 4);
  EXPECT_EQ(set.summary().line(), "4,079,673 parameters in 1104 tensors, F32, 15.6 MiB");
  EXPECT_EQ(set.warning(),
            f.path() + ": warning: 3 tensors are never read by inference (longstream.aggregator.camera_token, "
                       "longstream.aggregator.register_token, longstream.aggregator.patch_embed.mask_token)");
  const auto& v = set.get("longstream.aggregator.frame_blocks.0.attn.qkv.weight");
  EXPECT_EQ(v.shape, (std::vector<int64_t>{192, 64}));
  EXPECT_EQ(set.to_f32("longstream.scale_token"), f.to_f32("longstream.scale_token"));
  EXPECT_THROW(set.get("longstream.nothing"), WeightError);
}

TEST(WeightsWeightSet, AcceptsSamplerPrefix) {
  auto e = edited_tiny([](std::string& name, auto&, auto&) {
    name = "sampler." + name;
    return true;
  });
  auto f = e.open();
  WeightSet set = WeightSet::bind(f);
  EXPECT_EQ(set.summary().tensors, 1104u);
  EXPECT_TRUE(set.has("longstream.scale_token"));
  EXPECT_EQ(canonical_weight_name("sampler.longstream.x"), "longstream.x");
  EXPECT_EQ(canonical_weight_name("sampler.other.x"), "sampler.other.x");
}

TEST(WeightsWeightSet, MissingKeysAreAllNamed) {
  auto e = edited_tiny([](std::string& name, auto&, auto&) {
    return name != "longstream.scale_token" && name != "longstream.depth_head.norm.bias" &&
           name != "longstream.aggregator.camera_token";  // never read: not an error
  });
  auto f = e.open();
  const std::string msg = bind_error(f);
  EXPECT_EQ(msg, "edited.safetensors: weights do not match the model config: 2 missing (longstream.scale_token, "
                 "longstream.depth_head.norm.bias)");
}

TEST(WeightsWeightSet, ShapeMismatchIsNamed) {
  auto e = edited_tiny([](std::string& name, std::vector<int64_t>& shape, auto&) {
    if (name == "longstream.aggregator.frame_blocks.5.mlp.fc1.weight") shape = {64, 256};
    return true;
  });
  auto f = e.open();
  const std::string msg = bind_error(f);
  EXPECT_EQ(msg, "edited.safetensors: weights do not match the model config: 1 with the wrong shape "
                 "(longstream.aggregator.frame_blocks.5.mlp.fc1.weight [64, 256] (model [256, 64]))");
  EXPECT_EQ(msg.find('\n'), std::string::npos);
}

TEST(WeightsWeightSet, DtypesAndUnknownKeys) {
  auto e = edited_tiny([](std::string& name, auto&, DType& dtype) {
    if (name == "longstream.scale_token") dtype = DType::I32;
    if (name.find("rel_pose_head") != std::string::npos) dtype = DType::F16;
    if (name == "longstream.point_head.norm.bias") name = "longstream.extra.thing";
    return true;
  });
  auto f = e.open();
  EXPECT_EQ(bind_error(f), "edited.safetensors: weights do not match the model config: 1 missing "
                           "(longstream.point_head.norm.bias); 1 not F32/F16/BF16 (longstream.scale_token I32)");

  auto ok = edited_tiny([](std::string& name, auto&, DType& dtype) {
    if (name.find("rel_pose_head") != std::string::npos) dtype = DType::F16;
    if (name.find("depth_head.norm") != std::string::npos) dtype = DType::BF16;
    if (name == "longstream.aggregator.register_token") name = "optimizer.step";
    return true;
  });
  auto g = ok.open();
  WeightSet set = WeightSet::bind(g);
  EXPECT_NE(set.warning().find("2 tensors are never read by inference"), std::string::npos) << set.warning();
  EXPECT_NE(set.warning().find("; 1 unknown tensors are ignored (optimizer.step)"), std::string::npos) << set.warning();
  EXPECT_EQ(set.warning().find('\n'), std::string::npos);
  EXPECT_EQ(set.summary().tensors_by_dtype.at(DType::F16), 69u);
  EXPECT_EQ(set.summary().tensors_by_dtype.at(DType::BF16), 2u);
  EXPECT_NE(set.summary().line().find("F32(1032)+F16(69)+BF16(2)"), std::string::npos) << set.summary().line();
}

TEST(WeightsWeightSet, WrongConfigFails) {
  const SafetensorsFile& f = golden_file("tiny_weights.safetensors");
  const std::string msg = [&] {
    try {
      WeightSet::bind(f, ModelConfig::released());
    } catch (const WeightError& e) {
      return std::string(e.what());
    }
    return std::string();
  }();
  EXPECT_NE(msg.find("with the wrong shape"), std::string::npos);
  EXPECT_NE(msg.find("longstream.aggregator.patch_embed.blocks.2.norm1.weight"), std::string::npos);  // missing
  EXPECT_EQ(msg.find('\n'), std::string::npos);

  auto e = edited_tiny([](auto&, auto&, auto&) { return true; }, /*keep_config=*/false);
  auto g = e.open();
  EXPECT_NE(bind_error(g).find("no 'config' entry"), std::string::npos);
}

}  // namespace
}  // namespace longstream::weights
