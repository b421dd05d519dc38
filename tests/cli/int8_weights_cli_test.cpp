// Int8 weights end to end: `convert --weights-dtype int8` stores codes and scales, `verify
// --weights-dtype int8` on that file gives the same outputs bit for bit as on the f32 file
// (the device takes the stored codes and scales as they are), within the stated bound (0.1
// of max|ref|, docs/numerics.md); a device without 8-bit storage (SwiftShader) refuses
// --weights-dtype int8 in one line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <string>

#include "engine/weights/int8_weights.hpp"
#include "engine/weights/safetensors.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace {

using longstream::testing::golden_path;
using longstream::testing::run_longstream;
using longstream::testing::temp_dir;
namespace weights = longstream::weights;

TEST(Int8WeightsCli, ConvertedFileRunsAsTheQuantisedF32File) {
  const std::string dir = temp_dir("cli_int8_round_trip");
  const std::string stored = dir + "/tiny_int8.safetensors";
  const auto converted = run_longstream("convert --checkpoint " + golden_path("checkpoints/tiny_bare.pt") + " --config " +
                                            golden_path("checkpoints/tiny_config.json") + " --output " + stored +
                                            " --weights-dtype int8",
                                        dir);
  ASSERT_EQ(converted.code, 0) << converted.out << converted.err;
  EXPECT_NE(converted.out.find("(int8)"), std::string::npos) << converted.out;
  {
    const auto file = weights::SafetensorsFile::open(stored);
    const std::string qkv = "longstream.aggregator.frame_blocks.0.attn.qkv.weight";
    EXPECT_EQ(file.tensor(qkv).dtype, weights::DType::I8);
    EXPECT_EQ(file.tensor(weights::int8_scale_name(qkv)).dtype, weights::DType::F32);
    EXPECT_EQ(file.tensor("longstream.aggregator.frame_blocks.0.attn.qkv.bias").dtype, weights::DType::F32);
    // What int8 leaves in f32: an embedding, a head's last layer, a transposed conv.
    EXPECT_EQ(file.tensor("longstream.aggregator.patch_embed.patch_embed.proj.weight").dtype, weights::DType::F32);
    EXPECT_EQ(file.tensor("longstream.depth_head.scratch.output_conv2.2.weight").dtype, weights::DType::F32);
    EXPECT_EQ(file.tensor("longstream.depth_head.resize_layers.0.weight").dtype, weights::DType::F32);
  }
  const std::string io = " --io " + golden_path("tiny_io.safetensors");
  const auto from_stored = run_longstream("verify --weights-dtype int8 --max-error 0.1 --weights " + stored + io +
                                              " --dump " + dir + "/stored.safetensors",
                                          dir);
  ASSERT_EQ(from_stored.code, 0) << from_stored.out << from_stored.err;
  EXPECT_NE(from_stored.out.find("with int8 weights"), std::string::npos) << from_stored.out;
  EXPECT_NE(from_stored.out.find("all within --max-error"), std::string::npos) << from_stored.out;
  EXPECT_NE(from_stored.out.find("int8 matrices"), std::string::npos) << from_stored.out;  // the load summary
  const auto from_f32 = run_longstream("verify --weights-dtype int8 --weights " + golden_path("tiny_weights.safetensors") +
                                           io + " --dump " + dir + "/f32.safetensors",
                                       dir);
  ASSERT_EQ(from_f32.code, 0) << from_f32.out << from_f32.err;
  const auto a = weights::SafetensorsFile::open(dir + "/stored.safetensors");
  const auto b = weights::SafetensorsFile::open(dir + "/f32.safetensors");
  ASSERT_EQ(a.tensors().size(), b.tensors().size());
  ASSERT_GT(a.tensors().size(), 0u);
  for (size_t i = 0; i < a.tensors().size(); ++i) {
    ASSERT_EQ(a.tensors()[i].nbytes, b.tensors()[i].nbytes);
    EXPECT_EQ(std::memcmp(a.tensors()[i].data, b.tensors()[i].data, a.tensors()[i].nbytes), 0) << a.tensors()[i].name;
  }
  // Read as floats (codes * scales) by any other dtype: the f32 run of the stored file.
  const auto as_f32 = run_longstream("verify --weights " + stored + io, dir);
  EXPECT_NE(as_f32.out.find("stream_window/depth"), std::string::npos) << as_f32.out << as_f32.err;
}

TEST(Int8WeightsCli, DeviceWithoutEightBitStorageRefuses) {
  const char* swiftshader = "/usr/lib/chromium/vk_swiftshader_icd.json";
  if (!std::filesystem::exists(swiftshader)) GTEST_SKIP() << "no SwiftShader here (" << swiftshader << ")";
  const std::string dir = temp_dir("cli_int8_swiftshader");
  const char* previous = std::getenv("VK_ICD_FILENAMES");
  const std::string saved = previous ? previous : "";
  setenv("VK_ICD_FILENAMES", swiftshader, 1);
  const auto r = run_longstream("verify --weights-dtype int8 --weights " + golden_path("tiny_weights.safetensors") +
                                    " --io " + golden_path("tiny_io.safetensors"),
                                dir);
  if (previous) setenv("VK_ICD_FILENAMES", saved.c_str(), 1);
  else unsetenv("VK_ICD_FILENAMES");
  EXPECT_EQ(r.code, 1) << r.out << r.err;
  EXPECT_NE(r.err.find("--weights-dtype int8: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("lacks storageBuffer8BitAccess (8-bit storage buffers)"), std::string::npos) << r.err;
  // One line (beside the weight file's own warning about tensors inference never reads).
  size_t lines = 0;
  std::istringstream err(r.err);
  for (std::string line; std::getline(err, line);) lines += line.find(": warning: ") == std::string::npos;
  EXPECT_EQ(lines, 1u) << r.err;
}

}  // namespace
