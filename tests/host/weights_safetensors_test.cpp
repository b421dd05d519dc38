// Safetensors reader and writer: the golden file, a write/read round trip, and every
// kind of malformed file, each of which must give a one-line error naming the problem.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <string>

#include "engine/weights/safetensors.hpp"
#include "numeric/float16.hpp"
#include "tests/host/convert_test_archive.hpp"
#include "tests/support/golden.hpp"

namespace longstream::weights {
namespace {

using longstream::testing::golden_file;
using longstream::testing::golden_path;
using longstream::testing::read_file;
using longstream::testing::temp_dir;
using longstream::testing::write_file;

// A complete safetensors image from a header text and a data block.
std::string image(const std::string& header, const std::string& data) {
  std::string out(8, '\0');
  uint64_t n = header.size();
  for (int i = 0; i < 8; ++i) out[i] = static_cast<char>((n >> (8 * i)) & 0xff);
  return out + header + data;
}

// The message of the SafetensorsError that opening `bytes` throws ("" if none).
std::string open_error(const std::string& bytes) {
  try {
    SafetensorsFile::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "bad.safetensors");
  } catch (const SafetensorsError& e) {
    return e.what();
  }
  return "";
}

void expect_one_line_error(const std::string& bytes, const std::string& fragment) {
  const std::string msg = open_error(bytes);
  ASSERT_FALSE(msg.empty()) << "no error; expected one mentioning: " << fragment;
  EXPECT_NE(msg.find("bad.safetensors: "), std::string::npos) << msg;
  EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

const std::string kGoodHeader =
    R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F16","shape":[1,2],"data_offsets":[8,12]}})";

TEST(WeightsSafetensors, GoldenTinyWeightsOpen) {
  const SafetensorsFile& f = golden_file("tiny_weights.safetensors");
  EXPECT_EQ(f.tensors().size(), 1104u);
  size_t params = 0;
  for (const auto& t : f.tensors()) {
    EXPECT_EQ(t.dtype, DType::F32) << t.name;
    params += t.numel();
  }
  EXPECT_EQ(params, 4079673u);
  // Header order is kept.
  EXPECT_EQ(f.tensors().front().name, "longstream.scale_token");
  EXPECT_EQ(f.tensors().back().name, "longstream.scale_head.4.bias");
  const TensorView& pos = f.tensor("longstream.aggregator.patch_embed.pos_embed");
  EXPECT_EQ(pos.shape, (std::vector<int64_t>{1, 1370, 64}));
  EXPECT_EQ(pos.nbytes, 1370u * 64 * 4);
  for (const char* key : {"config", "torch_version", "official_commit", "generator", "init_rules"})
    EXPECT_TRUE(f.metadata().count(key)) << key;
  EXPECT_THROW(f.tensor("no.such.tensor"), SafetensorsError);
}

TEST(WeightsSafetensors, ReadsValuesAndConverts) {
  std::string data = longstream::testing::float_bytes({1.5f, -2.0f});
  uint16_t halves[2] = {numeric::float_to_half(0.25f), numeric::float_to_half(-3.0f)};
  data.append(reinterpret_cast<const char*>(halves), 4);
  const std::string bytes = image(kGoodHeader, data);
  auto f = SafetensorsFile::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "mem");
  EXPECT_EQ(f.to_f32("a"), (std::vector<float>{1.5f, -2.0f}));
  EXPECT_EQ(f.to_f32("b"), (std::vector<float>{0.25f, -3.0f}));
  EXPECT_EQ(f.to_f64("b"), (std::vector<double>{0.25, -3.0}));
  std::vector<uint16_t> h(2);
  copy_as_f16(f.tensor("a"), h);
  EXPECT_EQ(h[0], 0x3e00);  // 1.5
  EXPECT_EQ(h[1], 0xc000);  // -2
  std::vector<float> wrong(3);
  EXPECT_THROW(copy_as_f32(f.tensor("a"), wrong), SafetensorsError);
}

TEST(WeightsSafetensors, WriterRoundTripPadsHeaderAndKeepsOrder) {
  const std::string dir = temp_dir("st_roundtrip");
  const std::string path = dir + "/out.safetensors";
  SafetensorsWriter w;
  const std::vector<float> a = {1, 2, 3, 4, 5, 6};
  const int32_t b[3] = {7, -8, 9};
  w.add("z_first", DType::F32, {2, 3}, a.data(), a.size() * 4);
  w.add("a_second", DType::I32, {3}, b, sizeof b);
  w.add_deferred("scalar", DType::F64, {}, [](uint8_t* dst, size_t n) {
    ASSERT_EQ(n, 8u);
    double v = 0.125;
    std::memcpy(dst, &v, 8);
  });
  w.set_metadata("config", "{\"x\":1}");
  EXPECT_EQ(w.tensor_count(), 3u);
  EXPECT_EQ(w.data_bytes(), 24u + 12u + 8u);
  w.write(path, false);

  const std::string raw = read_file(path);
  uint64_t header_len = 0;
  std::memcpy(&header_len, raw.data(), 8);
  EXPECT_EQ(header_len % 8, 0u);
  EXPECT_EQ(raw.size(), 8 + header_len + 44);

  auto f = SafetensorsFile::open(path);
  ASSERT_EQ(f.tensors().size(), 3u);
  EXPECT_EQ(f.tensors()[0].name, "z_first");
  EXPECT_EQ(f.tensors()[1].name, "a_second");
  EXPECT_EQ(f.tensors()[2].name, "scalar");
  EXPECT_EQ(f.to_f32("z_first"), a);
  EXPECT_EQ(f.to_f64("a_second"), (std::vector<double>{7, -8, 9}));
  EXPECT_TRUE(f.tensor("scalar").shape.empty());
  EXPECT_EQ(f.to_f64("scalar"), (std::vector<double>{0.125}));
  EXPECT_EQ(f.metadata().at("config"), "{\"x\":1}");
  // No temporary files are left next to the output.
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(WeightsSafetensors, WriterRefusesToOverwriteUnlessAsked) {
  const std::string dir = temp_dir("st_overwrite");
  const std::string path = dir + "/out.safetensors";
  write_file(path, "precious");
  SafetensorsWriter w;
  float v = 1;
  w.add("t", DType::F32, {1}, &v, 4);
  try {
    w.write(path, false);
    FAIL() << "overwrote an existing file";
  } catch (const SafetensorsError& e) {
    EXPECT_NE(std::string(e.what()).find("refusing to overwrite"), std::string::npos) << e.what();
  }
  EXPECT_EQ(read_file(path), "precious");
  w.write(path, true);
  EXPECT_EQ(SafetensorsFile::open(path).to_f32("t"), std::vector<float>{1});
}

TEST(WeightsSafetensors, WriterRejectsBadTensors) {
  SafetensorsWriter w;
  float v[2] = {0, 0};
  EXPECT_THROW(w.add("t", DType::F32, {3}, v, 8), SafetensorsError);      // size mismatch
  EXPECT_THROW(w.add("", DType::F32, {2}, v, 8), SafetensorsError);       // empty name
  EXPECT_THROW(w.add("__metadata__", DType::F32, {2}, v, 8), SafetensorsError);
  EXPECT_THROW(w.add("n", DType::F32, {-2}, v, 8), SafetensorsError);     // negative dim
  w.add("t", DType::F32, {2}, v, 8);
  EXPECT_THROW(w.add("t", DType::F32, {2}, v, 8), SafetensorsError);      // duplicate
  EXPECT_THROW(w.write("/nonexistent-folder/x.safetensors", false), SafetensorsError);
}

TEST(WeightsSafetensors, WriterLeavesNothingWhenProducerThrows) {
  const std::string dir = temp_dir("st_producer_throws");
  SafetensorsWriter w;
  w.add_deferred("t", DType::F32, {4}, [](uint8_t*, size_t) { throw std::runtime_error("source unreadable"); });
  EXPECT_THROW(w.write(dir + "/out.safetensors", false), std::runtime_error);
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(WeightsSafetensorsBadInput, TruncatedFile) {
  const std::string data(12, '\0');
  const std::string good = image(kGoodHeader, data);
  expect_one_line_error(good.substr(0, 5), "too short for the 8-byte header length");
  expect_one_line_error(good.substr(0, good.size() - 3), "outside the");  // data block cut short
  // Every prefix of a valid file is rejected (or, for the full file, accepted) without a crash.
  for (size_t n = 0; n < good.size(); ++n) EXPECT_FALSE(open_error(good.substr(0, n)).empty()) << n;
  EXPECT_TRUE(open_error(good).empty());
}

TEST(WeightsSafetensorsBadInput, TruncatedFileOnDisk) {
  const std::string dir = temp_dir("st_truncated");
  const std::string full = read_file(golden_path("tiny_weights.safetensors"));
  write_file(dir + "/cut.safetensors", full.substr(0, full.size() / 2));
  try {
    SafetensorsFile::open(dir + "/cut.safetensors");
    FAIL() << "opened a truncated file";
  } catch (const SafetensorsError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cut.safetensors: tensor"), std::string::npos) << msg;
    EXPECT_NE(msg.find("outside the"), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  EXPECT_THROW(SafetensorsFile::open(dir + "/absent.safetensors"), SafetensorsError);
}

TEST(WeightsSafetensorsBadInput, HeaderLengthLargerThanFile) {
  std::string bytes = image(kGoodHeader, std::string(12, '\0'));
  bytes[0] = '\xff';
  bytes[1] = '\xff';
  expect_one_line_error(bytes, "header length 65535 exceeds");
  std::string huge = bytes;
  for (int i = 0; i < 8; ++i) huge[i] = '\xff';
  expect_one_line_error(huge, "exceeds");
  expect_one_line_error(image("", ""), "header length is 0");
}

TEST(WeightsSafetensorsBadInput, NonJsonHeader) {
  expect_one_line_error(image("this is not json", ""), "header is not valid JSON");
  expect_one_line_error(image("{\"a\":{\"dtype\":\"F32\",", ""), "header is not valid JSON");
  expect_one_line_error(image("[1,2,3]", ""), "not an object");
  expect_one_line_error(image("{\"a\":{\"x\":[[[[1]]]]}}", ""), "nested deeper");
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4]},"a":{"dtype":"F32","shape":[1],"data_offsets":[4,8]}})",
                              std::string(8, '\0')),
                        "duplicate keys");
}

TEST(WeightsSafetensorsBadInput, UnknownDtype) {
  expect_one_line_error(image(R"({"w":{"dtype":"F17","shape":[1],"data_offsets":[0,4]}})", std::string(4, '\0')),
                        "tensor 'w' has unknown dtype 'F17'");
  expect_one_line_error(image(R"({"w":{"dtype":5,"shape":[1],"data_offsets":[0,4]}})", std::string(4, '\0')),
                        "dtype is not a string");
}

TEST(WeightsSafetensorsBadInput, OverlappingRanges) {
  expect_one_line_error(
      image(R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]},"b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})",
            std::string(12, '\0')),
      "byte ranges of tensors 'a' and 'b' overlap");
  // Empty tensors may share an offset.
  EXPECT_TRUE(open_error(image(R"({"a":{"dtype":"F32","shape":[0],"data_offsets":[4,4]},"b":{"dtype":"F32","shape":[2],"data_offsets":[0,8]}})",
                               std::string(8, '\0')))
                  .empty());
}

TEST(WeightsSafetensorsBadInput, RangeOutsideFile) {
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[4],"data_offsets":[0,16]}})", std::string(8, '\0')),
                        "lies outside the 8-byte data block");
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[18446744073709551612,0]}})", ""),
                        "is before begin");
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[-4,0]}})", ""),
                        "data_offsets must be two non-negative integers");
}

TEST(WeightsSafetensorsBadInput, ShapeByteMismatch) {
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", std::string(8, '\0')),
                        "shape needs 12 bytes of F32 but data_offsets span 8");
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[-1],"data_offsets":[0,8]}})", std::string(8, '\0')),
                        "non-negative integers");
  expect_one_line_error(
      image(R"({"a":{"dtype":"F32","shape":[4294967296,4294967296,4294967296],"data_offsets":[0,8]}})", std::string(8, '\0')),
      "shape is too large");
}

TEST(WeightsSafetensorsBadInput, MalformedEntries) {
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[1]}})", ""), "has no 'data_offsets'");
  expect_one_line_error(image(R"({"a":{"dtype":"F32","shape":[1],"data_offsets":[0,4],"extra":1}})", std::string(4, '\0')),
                        "unexpected field 'extra'");
  expect_one_line_error(image(R"({"a":7})", ""), "entry is not an object");
  expect_one_line_error(image(R"({"__metadata__":{"k":3}})", ""), "__metadata__ entry 'k' is not a string");
  expect_one_line_error(image(R"({"__metadata__":[1]})", ""), "__metadata__ is not an object");
}

}  // namespace
}  // namespace longstream::weights
