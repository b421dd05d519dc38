// Converting the golden torch.save fixtures reproduces tiny_weights.safetensors bit for
// bit, in all three checkpoint layouts; reading the fixtures directly exercises the
// shared-storage and non-contiguous tensors they contain.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "engine/convert/convert_checkpoint.hpp"
#include "engine/convert/torch_checkpoint.hpp"
#include "engine/weights/model_config.hpp"
#include "engine/weights/weight_set.hpp"
#include "numeric/float16.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/param_names.hpp"

namespace longstream::convert {
namespace {

using longstream::testing::golden_file;
using longstream::testing::golden_path;
using longstream::testing::temp_dir;
using weights::DType;
using weights::SafetensorsFile;

ConvertReport convert_fixture(const std::string& fixture, const std::string& output, DType dtype = DType::F32) {
  ConvertOptions opt;
  opt.checkpoint = golden_path("checkpoints/" + fixture);
  opt.output = output;
  opt.dtype = dtype;
  opt.config_path = golden_path("checkpoints/tiny_config.json");
  return convert_checkpoint(opt);
}

class ConvertFixture : public ::testing::TestWithParam<const char*> {};

TEST_P(ConvertFixture, ReproducesGoldenWeightsBitForBit) {
  const std::string out = temp_dir("convert") + "/tiny.safetensors";
  const ConvertReport report = convert_fixture(GetParam(), out);
  EXPECT_EQ(report.tensors_written, 1104u);
  EXPECT_EQ(report.parameters, 4079673);
  EXPECT_EQ(report.bytes, 4079673u * 4);
  EXPECT_TRUE(report.missing.empty());

  const SafetensorsFile& golden = golden_file("tiny_weights.safetensors");
  const SafetensorsFile mine = SafetensorsFile::open(out);
  ASSERT_EQ(mine.tensors().size(), golden.tensors().size());
  for (size_t i = 0; i < golden.tensors().size(); ++i) {
    const auto& g = golden.tensors()[i];
    const auto& m = mine.tensors()[i];
    ASSERT_EQ(m.name, g.name) << i;
    EXPECT_EQ(m.dtype, DType::F32);
    EXPECT_EQ(m.shape, g.shape) << g.name;
    ASSERT_EQ(m.nbytes, g.nbytes) << g.name;
    EXPECT_EQ(std::memcmp(m.data, g.data, g.nbytes), 0) << g.name;
  }
  // The embedded config is the one given, and the engine accepts the file.
  EXPECT_EQ(weights::config_from_weights(mine), weights::config_from_weights(golden));
  EXPECT_EQ(weights::WeightSet::bind(mine).summary().tensors, 1104u);
  EXPECT_EQ(mine.metadata().at("source_checkpoint"), GetParam());
}

INSTANTIATE_TEST_SUITE_P(AllLayouts, ConvertFixture,
                         ::testing::Values("tiny_model_key.pt", "tiny_state_dict_sampler_prefix.pt", "tiny_bare.pt"),
                         longstream::testing::StringParamName());

TEST(ConvertCheckpoint, StateDictSelectionPerLayout) {
  struct Case {
    const char* file;
    const char* source;
    bool stripped;
    size_t ignored;
  } cases[] = {{"tiny_model_key.pt", "model", false, 0},
               {"tiny_state_dict_sampler_prefix.pt", "state_dict", true, 0},
               {"tiny_bare.pt", "top level", false, 0}};
  for (const auto& c : cases) {
    TorchCheckpoint ckpt = TorchCheckpoint::open(golden_path(std::string("checkpoints/") + c.file));
    StateDict sd = select_state_dict(ckpt);
    EXPECT_EQ(sd.source, c.source) << c.file;
    EXPECT_EQ(sd.stripped_sampler_prefix, c.stripped) << c.file;
    EXPECT_EQ(sd.tensors.size(), 1104u) << c.file;
    EXPECT_EQ(sd.non_tensor_keys.size(), c.ignored) << c.file;
    EXPECT_EQ(sd.tensors.front().first, "longstream.scale_token") << c.file;
    EXPECT_EQ(ckpt.root_folder(), std::string(c.file).substr(0, std::string(c.file).size() - 3));
  }
}

TEST(ConvertCheckpoint, ModelKeyFixtureKeepsOtherEntriesOpaque) {
  TorchCheckpoint ckpt = TorchCheckpoint::open(golden_path("checkpoints/tiny_model_key.pt"));
  const PyValue& root = ckpt.root();
  ASSERT_TRUE(root.is(PyValue::Type::Dict));
  EXPECT_EQ(root.get("epoch")->integer, 50);
  EXPECT_EQ(root.get("step")->integer, 123456);
  EXPECT_TRUE(std::isinf(root.get("best_metric")->number));
  EXPECT_TRUE(root.get("note")->is(PyValue::Type::None));
  const PyValue* args = root.get("args");
  ASSERT_TRUE(args->is(PyValue::Type::Object));
  EXPECT_EQ(args->text, "argparse.Namespace");
  ASSERT_NE(args->state, nullptr);
  EXPECT_EQ(args->state->get("name")->text, "longstream");
  EXPECT_EQ(args->state->get("lr")->number, 4e-06);
  ASSERT_EQ(args->state->get("window")->items.size(), 2u);
  EXPECT_EQ(args->state->get("window")->items[1]->integer, 48);
  const PyValue* optimizer = root.get("optimizer");
  ASSERT_TRUE(optimizer->is(PyValue::Type::Dict));
  const PyValue* groups = optimizer->get("param_groups");
  ASSERT_TRUE(groups->is(PyValue::Type::List));
  EXPECT_EQ(groups->items[0]->get("betas")->items[1]->number, 0.999);
}

TEST(ConvertCheckpoint, SharedStorageAndNonContiguousTensors) {
  TorchCheckpoint ckpt = TorchCheckpoint::open(golden_path("checkpoints/tiny_model_key.pt"));
  StateDict sd = select_state_dict(ckpt);
  auto find = [&](const std::string& name) -> const TensorRef* {
    for (const auto& [n, t] : sd.tensors)
      if (n == name) return t;
    return nullptr;
  };
  const TensorRef* qkv = find("longstream.aggregator.frame_blocks.0.attn.qkv.weight");
  const TensorRef* proj = find("longstream.aggregator.frame_blocks.0.attn.proj.weight");
  const TensorRef* fc1 = find("longstream.aggregator.global_blocks.3.mlp.fc1.weight");
  ASSERT_TRUE(qkv && proj && fc1);
  EXPECT_EQ(qkv->storage, proj->storage);  // one storage, two views
  EXPECT_NE(qkv->offset, proj->offset);
  EXPECT_FALSE(fc1->is_contiguous());
  EXPECT_EQ(fc1->strides, (std::vector<int64_t>{1, 256}));

  const SafetensorsFile& golden = golden_file("tiny_weights.safetensors");
  for (const auto& [name, t] : std::vector<std::pair<std::string, const TensorRef*>>{
           {"longstream.aggregator.frame_blocks.0.attn.qkv.weight", qkv},
           {"longstream.aggregator.frame_blocks.0.attn.proj.weight", proj},
           {"longstream.aggregator.global_blocks.3.mlp.fc1.weight", fc1}}) {
    std::vector<float> out(t->numel());
    ckpt.copy_tensor(*t, DType::F32, reinterpret_cast<uint8_t*>(out.data()));
    EXPECT_EQ(out, golden.to_f32(name)) << name;
  }
}

TEST(ConvertCheckpoint, HalfPrecisionOutput) {
  const std::string out = temp_dir("convert_f16") + "/tiny16.safetensors";
  const ConvertReport report = convert_fixture("tiny_bare.pt", out, DType::F16);
  EXPECT_EQ(report.bytes, 4079673u * 2);
  const SafetensorsFile& golden = golden_file("tiny_weights.safetensors");
  const SafetensorsFile mine = SafetensorsFile::open(out);
  ASSERT_EQ(mine.tensors().size(), 1104u);
  for (const auto& g : golden.tensors()) {
    const auto& m = mine.tensor(g.name);
    ASSERT_EQ(m.dtype, DType::F16);
    const std::vector<float> ref = golden.to_f32(g.name);
    for (size_t i = 0; i < ref.size(); ++i) {
      uint16_t h;
      std::memcpy(&h, m.data + 2 * i, 2);
      ASSERT_EQ(h, numeric::float_to_half(ref[i])) << g.name << "[" << i << "]";
    }
  }
  EXPECT_EQ(weights::WeightSet::bind(mine).summary().line(), "4,079,673 parameters in 1104 tensors, F16, 7.8 MiB");
}

TEST(ConvertCheckpoint, ReleasedConfigByDefault) {
  // The tiny checkpoint does not fit the released config: the converter says which
  // tensors are wrong and writes nothing.
  ConvertOptions opt;
  opt.checkpoint = golden_path("checkpoints/tiny_bare.pt");
  opt.output = temp_dir("convert_released") + "/x.safetensors";
  try {
    convert_checkpoint(opt);
    FAIL();
  } catch (const CheckpointError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("checkpoint does not match the model config"), std::string::npos) << msg.substr(0, 300);
    EXPECT_NE(msg.find("longstream.scale_token [64] (model [1024])"), std::string::npos);
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  EXPECT_FALSE(std::filesystem::exists(opt.output));
}

TEST(ConvertCheckpoint, RefusesToOverwrite) {
  const std::string out = temp_dir("convert_overwrite") + "/tiny.safetensors";
  convert_fixture("tiny_bare.pt", out);
  EXPECT_THROW(convert_fixture("tiny_bare.pt", out), weights::SafetensorsError);
  ConvertOptions opt;
  opt.checkpoint = golden_path("checkpoints/tiny_model_key.pt");
  opt.output = out;
  opt.config_path = golden_path("checkpoints/tiny_config.json");
  opt.overwrite = true;
  EXPECT_EQ(convert_checkpoint(opt).tensors_written, 1104u);
}

TEST(ConvertCheckpoint, ReportText) {
  ConvertReport r;
  r.state_dict_source = "state_dict";
  r.stripped_sampler_prefix = true;
  r.tensors_written = 2;
  r.parameters = 10;
  r.bytes = 40;
  r.ignored = {"a", "b"};
  EXPECT_EQ(r.text(),
            "state dict: state_dict (stripped the 'sampler.' prefix)\n"
            "tensors written: 2 (10 parameters, 40 bytes)\n"
            "keys ignored: 2 (a, b)\n"
            "keys missing: 0\n");
}

}  // namespace
}  // namespace longstream::convert
