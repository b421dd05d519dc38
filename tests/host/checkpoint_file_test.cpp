// The checkpoint container (engine/stream/checkpoint_file.*): a round trip keeps every
// section, and every truncation, every flipped byte, another version or magic, and a
// section read past its end are one CheckpointError.
#include <gtest/gtest.h>

#include "engine/stream/checkpoint_file.hpp"

namespace longstream::stream {
namespace {

CheckpointFile example() {
  CheckpointFile file;
  ByteWriter w;
  w.put<int64_t>(42);
  const float values[3] = {1.5f, -0.0f, 3e-38f};
  w.put_array(values, 3);
  w.put_string("abc");
  file.add("numbers", w.take());
  file.add("empty", "");
  return file;
}

std::string error_of(const std::string& bytes) {
  try {
    decode_checkpoint(bytes);
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

TEST(CheckpointFile, RoundTripKeepsEverySectionAndField) {
  const std::string bytes = encode_checkpoint(example());
  EXPECT_EQ(bytes.substr(0, 8), "LSVKCKPT");
  const CheckpointFile file = decode_checkpoint(bytes);
  EXPECT_EQ(file.sections, example().sections);
  ByteReader r(file.section("numbers"), "numbers");
  EXPECT_EQ(r.get<int64_t>(), 42);
  EXPECT_EQ(r.get_array<float>(3), (std::vector<float>{1.5f, -0.0f, 3e-38f}));
  EXPECT_EQ(r.get_string(), "abc");
  r.finish();
  EXPECT_EQ(encode_checkpoint(file), bytes);
}

TEST(CheckpointFile, EveryTruncationAndEveryFlippedByteIsRefused) {
  const std::string bytes = encode_checkpoint(example());
  for (size_t n = 0; n < bytes.size(); ++n) EXPECT_NE(error_of(bytes.substr(0, n)), "") << n;
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string flipped = bytes;
    flipped[i] = char(flipped[i] ^ 0x01);
    EXPECT_NE(error_of(flipped), "") << i;
  }
  EXPECT_EQ(error_of(bytes + "x"), "checkpoint has 1 bytes after its end");
  std::string other_version = bytes;
  other_version[8] = 2;
  EXPECT_EQ(error_of(other_version), "checkpoint has format version 2; this build reads version 1");
  EXPECT_EQ(error_of("PK\x03\x04 not a checkpoint at all"),
            "checkpoint is not a longstream-vk session checkpoint (no LSVKCKPT magic)");
}

TEST(CheckpointFile, ReadersStopAtTheirSectionsEnd) {
  const CheckpointFile file = decode_checkpoint(encode_checkpoint(example()));
  ByteReader r(file.section("numbers"), "numbers");
  r.get<int64_t>();
  EXPECT_THROW(r.get_array<float>(4), CheckpointError);  // holds 3
  ByteReader e(file.section("empty"), "empty");
  try {
    e.get<uint32_t>();
    FAIL() << "read past the end";
  } catch (const CheckpointError& err) {
    EXPECT_STREQ(err.what(), "checkpoint section 'empty' is truncated");
  }
  ByteReader left(file.section("numbers"), "numbers");
  left.get<int64_t>();
  EXPECT_THROW(left.finish(), CheckpointError);
  EXPECT_THROW(file.section("missing"), CheckpointError);
}

}  // namespace
}  // namespace longstream::stream
