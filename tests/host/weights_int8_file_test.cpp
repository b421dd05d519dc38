// Int8 weights on the host (engine/weights/int8_weights.hpp, numeric/int8_rows.hpp): the
// quantisation's step bound and its idempotence (stored codes quantised again with their
// scales are the same codes), an int8 weight file's layout, its strict binding (codes
// without their scales are refused, naming the key) and its f32 view (codes * scales).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "engine/weights/builtin_configs.hpp"
#include "engine/weights/int8_weights.hpp"
#include "engine/weights/random_weights.hpp"
#include "engine/weights/weight_set.hpp"
#include "numeric/int8_rows.hpp"
#include "tests/support/golden.hpp"

namespace longstream::weights {
namespace {

TEST(NumericInt8Rows, WithinHalfAStepAndIdempotent) {
  std::vector<float> w(3 * 50);
  for (size_t i = 0; i < w.size(); ++i) w[i] = std::sin(float(i) * 0.37f) * (i < 50 ? 3.0f : 0.01f);
  for (size_t c = 0; c < 50; ++c) w[100 + c] = 0.0f;  // an all-zero row: scale 1, codes 0
  const numeric::Int8Rows q = numeric::quantize_rows(w, 3);
  ASSERT_EQ(q.scales.size(), 3u);
  EXPECT_EQ(q.scales[2], 1.0f);
  const std::vector<float> back = numeric::dequantize_rows(q);
  for (size_t i = 0; i < w.size(); ++i) {
    ASSERT_LE(std::fabs(back[i] - w[i]), q.scales[i / 50] / 2 * (1 + 1e-6f)) << i;
    ASSERT_LE(std::abs(int(q.codes[i])), 127);
  }
  EXPECT_EQ(numeric::quantize_rows_with(back, q.scales).codes, q.codes);
  const numeric::Int8Rows again = numeric::quantize_rows(back, 3);
  EXPECT_EQ(again.codes, q.codes);
  EXPECT_THROW(numeric::quantize_rows(w, 7), std::invalid_argument);
}

TEST(WeightsInt8File, StoresCodesAndScalesAndBindsThemStrictly) {
  const std::string dir = longstream::testing::temp_dir("int8_file");
  const ModelConfig tiny = tiny_config();
  write_random_weights(tiny, 7, DType::I8, dir + "/tiny_int8.safetensors", false);
  const auto file = SafetensorsFile::open(dir + "/tiny_int8.safetensors");
  const WeightSet set = WeightSet::bind(file);
  const RandomWeights random(tiny, 7);
  size_t int8_tensors = 0;
  for (const WeightSpec& spec : set.manifest()) {
    if (!spec.used) continue;
    const TensorView& t = file.tensor(spec.name);
    if (!stored_as_int8(spec)) {
      EXPECT_EQ(t.dtype, DType::F32) << spec.name;
      EXPECT_EQ(set.int8_scales(spec.name), nullptr) << spec.name;
      continue;
    }
    ++int8_tensors;
    ASSERT_EQ(t.dtype, DType::I8) << spec.name;
    ASSERT_NE(set.int8_scales(spec.name), nullptr) << spec.name;
    const numeric::Int8Rows q = numeric::quantize_rows(random.generate(spec.name), spec.shape[0]);
    EXPECT_EQ(std::memcmp(t.data, q.codes.data(), q.codes.size()), 0) << spec.name;
    EXPECT_EQ(set.to_f32(spec.name), numeric::dequantize_rows(q)) << spec.name;
  }
  EXPECT_GT(int8_tensors, 50u);
  EXPECT_TRUE(set.warning().find("_scale") == std::string::npos) << set.warning();  // scales are known keys

  // The same file without one weight's scales: refused, naming the weight.
  const std::string qkv = "longstream.aggregator.frame_blocks.0.attn.qkv.weight";
  SafetensorsWriter writer;
  for (const TensorView& t : file.tensors())
    if (t.name != int8_scale_name(qkv)) writer.add(t.name, t.dtype, t.shape, t.data, t.nbytes);
  for (const auto& [key, value] : file.metadata()) writer.set_metadata(key, value);
  writer.write(dir + "/no_scale.safetensors", false);
  const auto broken = SafetensorsFile::open(dir + "/no_scale.safetensors");
  try {
    WeightSet::bind(broken);
    FAIL() << "codes without scales were bound";
  } catch (const WeightError& e) {
    EXPECT_NE(std::string(e.what()).find(qkv + " I8 without F32 scales " + int8_scale_name(qkv)), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace longstream::weights
