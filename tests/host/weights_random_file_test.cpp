// Random weights as a file (`longstream convert --random-weights`): every manifest tensor
// under its official name, the generator's values bit for bit (F32) or rounded once (F16),
// the config in the metadata, strict binding, and no overwrite without asking.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include "engine/weights/builtin_configs.hpp"
#include "engine/weights/random_weights.hpp"
#include "engine/weights/weight_set.hpp"
#include "numeric/float16.hpp"
#include "tests/support/golden.hpp"

namespace longstream::weights {
namespace {

TEST(WeightsRandomFile, HoldsEveryTensorOfTheGeneratorBitForBit) {
  const std::string path = longstream::testing::temp_dir("random_file") + "/tiny.safetensors";
  const ModelConfig tiny = tiny_config();
  const RandomWeightsFile report = write_random_weights(tiny, 7, DType::F32, path, false);
  const RandomWeights random(tiny, 7);
  EXPECT_EQ(report.tensors, random.manifest().size());
  EXPECT_EQ(report.parameters, parameter_count(random.manifest()));
  EXPECT_EQ(report.bytes, uint64_t(report.parameters) * 4);

  const auto file = SafetensorsFile::open(path);
  ASSERT_TRUE(file.metadata().count("config"));
  EXPECT_EQ(ModelConfig::parse(file.metadata().at("config")).to_json(), tiny.to_json());
  EXPECT_EQ(file.metadata().at("random_weights_seed"), "7");
  // Strict: every tensor inference reads, right shapes; the never-read ones are there as in
  // the official state dict (and named by the warning), nothing unknown.
  const WeightSet set = WeightSet::bind(file);
  EXPECT_NE(set.warning().find("never read by inference"), std::string::npos) << set.warning();
  EXPECT_EQ(set.warning().find("unknown"), std::string::npos) << set.warning();
  for (const WeightSpec& w : random.manifest()) {  // also the ones inference never reads
    ASSERT_TRUE(file.has(w.name)) << w.name;
    EXPECT_EQ(file.tensor(w.name).dtype, DType::F32) << w.name;
    EXPECT_EQ(file.tensor(w.name).shape, w.shape) << w.name;
    const std::vector<float> expected = random.generate(w.name), got = file.to_f32(w.name);
    ASSERT_EQ(got.size(), expected.size()) << w.name;
    EXPECT_EQ(std::memcmp(got.data(), expected.data(), got.size() * sizeof(float)), 0) << w.name;
  }
  EXPECT_THROW(write_random_weights(tiny, 7, DType::F32, path, false), SafetensorsError);
  EXPECT_NO_THROW(write_random_weights(tiny, 8, DType::F32, path, true));
  EXPECT_EQ(SafetensorsFile::open(path).metadata().at("random_weights_seed"), "8");
}

TEST(WeightsRandomFile, F16RoundsEveryValueOnce) {
  const std::string path = longstream::testing::temp_dir("random_file_f16") + "/tiny.safetensors";
  const ModelConfig tiny = tiny_config();
  const RandomWeightsFile report = write_random_weights(tiny, RandomWeights::kDefaultSeed, DType::F16, path, false);
  EXPECT_EQ(report.bytes, uint64_t(report.parameters) * 2);
  const auto file = SafetensorsFile::open(path);
  const RandomWeights random(tiny);
  const std::string name = "longstream.aggregator.frame_blocks.0.mlp.fc1.weight";
  EXPECT_EQ(file.tensor(name).dtype, DType::F16);
  const std::vector<float> expected = random.generate(name), got = file.to_f32(name);
  ASSERT_EQ(got.size(), expected.size());
  for (size_t i = 0; i < got.size(); ++i)
    ASSERT_EQ(got[i], numeric::half_to_float(numeric::float_to_half(expected[i]))) << i;
  EXPECT_THROW(write_random_weights(tiny, 1, DType::BF16, path + "2", false), std::invalid_argument);
}

}  // namespace
}  // namespace longstream::weights
