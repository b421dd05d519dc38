// The ROS 2 recording's encoders (docs/robotics.md): CDR bytes as ROS 2 lays them out,
// and MCAP files whose records, indexes and summary are read back here by a small parser
// of the spec (the independent readers from PyPI check the same files in
// tests/robotics/mcap_recording_test.py).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <lz4frame.h>
#include <zstd.h>

#include "io/formats/cdr_writer.hpp"
#include "io/formats/mcap_writer.hpp"
#include "tests/support/golden.hpp"

namespace longstream::io {
namespace {

namespace fs = std::filesystem;

TEST(CdrWriter, AlignsEachPrimitiveFromTheEndOfTheEncapsulationHeader) {
  CdrWriter w;
  w.u8(7);
  w.f64(1.0);    // 7 bytes of padding first
  w.str("ab");   // uint32 length 3 (with the NUL), then "ab\0"
  w.u32(5);      // after 8 + 8 + 4 + 3 bytes: one byte of padding
  w.byte_sequence(std::vector<uint8_t>{9, 8});
  const std::vector<uint8_t> want = {0, 1, 0, 0,                        // CDR_LE
                                     7, 0, 0, 0, 0, 0, 0, 0,            // u8 + pad
                                     0, 0, 0, 0, 0, 0, 0xf0, 0x3f,      // 1.0
                                     3, 0, 0, 0, 'a', 'b', 0, 0,        // "ab", pad
                                     5, 0, 0, 0,                        // u32
                                     2, 0, 0, 0, 9, 8};                 // uint8[]
  EXPECT_EQ(w.take(), want);
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

template <typename T>
T get(const std::string& b, size_t& at) {
  T v;
  EXPECT_LE(at + sizeof(T), b.size());
  std::memcpy(&v, b.data() + at, sizeof(T));
  at += sizeof(T);
  return v;
}
std::string get_str(const std::string& b, size_t& at) {
  const auto n = get<uint32_t>(b, at);
  std::string s = b.substr(at, n);
  at += n;
  return s;
}

struct Record {
  uint8_t op;
  uint64_t offset;  // of its opcode
  std::string body;
};
// The records between `from` and `to`; every one must be whole.
std::vector<Record> records(const std::string& b, size_t from, size_t to) {
  std::vector<Record> out;
  size_t at = from;
  while (at < to) {
    const uint64_t start = at;
    const auto op = get<uint8_t>(b, at);
    const auto len = get<uint64_t>(b, at);
    EXPECT_LE(at + len, to) << "a torn record at " << start;
    if (at + len > to) break;
    out.push_back({op, start, b.substr(at, len)});
    at += len;
  }
  return out;
}

uint32_t crc32(const std::string& s) {
  uint32_t crc = 0xffffffffu;
  for (unsigned char c : s) {
    crc ^= c;
    for (int k = 0; k < 8; ++k) crc = crc & 1 ? 0xEDB88320u ^ (crc >> 1) : crc >> 1;
  }
  return ~crc;
}

std::string decompress(const std::string& kind, const std::string& data, size_t size) {
  if (kind.empty()) return data;
  std::string out(size, '\0');
  if (kind == "zstd") {
    EXPECT_EQ(ZSTD_decompress(out.data(), size, data.data(), data.size()), size);
  } else {
    EXPECT_EQ(kind, "lz4");
    LZ4F_dctx* ctx = nullptr;
    LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION);
    size_t out_size = size, in_size = data.size();
    LZ4F_decompress(ctx, out.data(), &out_size, data.data(), &in_size, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    EXPECT_EQ(out_size, size);
  }
  return out;
}

const RosSchema kSchemaA{"pkg/msg/A", "uint32 v\n"}, kSchemaB{"pkg/msg/B", "string s\n"};

struct Topics {
  std::vector<RosTopic> list{{"/a", &kSchemaA}, {"/b", &kSchemaB}, {"/a2", &kSchemaA}};
};

RosMessage message(const Topics& t, int i) {
  CdrWriter w;
  w.u32(uint32_t(i));
  w.str(std::string(size_t(i % 7), 'x'));
  return {&t.list[size_t(i % 3)], uint64_t(1000 + 10 * i), w.take()};
}

// What a reader that seeks finds: the summary, its offsets and the indexes, all checked.
struct Parsed {
  std::map<uint16_t, uint64_t> channel_counts;
  uint64_t messages = 0, chunks = 0;
  uint64_t indexed = 0, chunk_indexes = 0;  // message index entries and chunk indexes followed
  size_t schemas = 0, channels = 0;
};

Parsed parse_indexed(const std::string& b) {
  Parsed p;
  EXPECT_EQ(b.substr(0, 8), std::string("\x89MCAP0\r\n", 8));
  EXPECT_EQ(b.substr(b.size() - 8), std::string("\x89MCAP0\r\n", 8));
  const auto footer = records(b, b.size() - 8 - 29, b.size() - 8);
  EXPECT_EQ(footer.size(), 1u);
  EXPECT_EQ(footer[0].op, 0x02);
  size_t at = 0;
  const auto summary_start = get<uint64_t>(footer[0].body, at);
  const auto offsets_start = get<uint64_t>(footer[0].body, at);
  const auto crc = get<uint32_t>(footer[0].body, at);
  EXPECT_EQ(crc, crc32(b.substr(summary_start, b.size() - 8 - 4 - summary_start)));
  // The data section ends with DataEnd, whose CRC covers the file from the magic.
  const auto data_end = records(b, summary_start - 13, summary_start);
  EXPECT_EQ(data_end.at(0).op, 0x0F);
  at = 0;
  EXPECT_EQ(get<uint32_t>(data_end[0].body, at), crc32(b.substr(0, summary_start - 13)));

  for (const Record& so : records(b, offsets_start, b.size() - 8 - 29)) {
    EXPECT_EQ(so.op, 0x0E);
    at = 0;
    const auto group = get<uint8_t>(so.body, at);
    const auto start = get<uint64_t>(so.body, at), length = get<uint64_t>(so.body, at);
    for (const Record& r : records(b, start, start + length)) {
      EXPECT_EQ(r.op, group);
      size_t q = 0;
      if (r.op == 0x03) ++p.schemas;
      if (r.op == 0x04) ++p.channels;
      if (r.op == 0x0B) {
        p.messages = get<uint64_t>(r.body, q);
        q += 2 + 4 + 4 + 4;
        p.chunks = get<uint32_t>(r.body, q);
        q += 16;
        const auto n = get<uint32_t>(r.body, q);
        for (size_t e = 0; e < n / 10; ++e) {
          const auto id = get<uint16_t>(r.body, q);
          p.channel_counts[id] = get<uint64_t>(r.body, q);
        }
      }
      if (r.op == 0x08) {  // a chunk index: its chunk and message indexes where it says
        ++p.chunk_indexes;
        q += 16;
        const auto chunk_at = get<uint64_t>(r.body, q), chunk_len = get<uint64_t>(r.body, q);
        const auto map_len = get<uint32_t>(r.body, q);
        std::map<uint16_t, uint64_t> index_at;
        for (size_t e = 0; e < map_len / 10; ++e) {
          const auto id = get<uint16_t>(r.body, q);
          index_at[id] = get<uint64_t>(r.body, q);
        }
        const auto index_len = get<uint64_t>(r.body, q);
        const std::string compression = get_str(r.body, q);
        const auto compressed = get<uint64_t>(r.body, q), uncompressed = get<uint64_t>(r.body, q);
        const auto chunk = records(b, chunk_at, chunk_at + chunk_len);
        EXPECT_EQ(chunk.at(0).op, 0x06);
        size_t c = 16;
        EXPECT_EQ(get<uint64_t>(chunk[0].body, c), uncompressed);
        const auto chunk_crc = get<uint32_t>(chunk[0].body, c);
        EXPECT_EQ(get_str(chunk[0].body, c), compression);
        EXPECT_EQ(get<uint64_t>(chunk[0].body, c), compressed);
        const std::string inner = decompress(compression, chunk[0].body.substr(c), uncompressed);
        EXPECT_EQ(crc32(inner), chunk_crc);
        const auto indexes = records(b, chunk_at + chunk_len, chunk_at + chunk_len + index_len);
        EXPECT_EQ(indexes.size(), index_at.size());
        for (const Record& mi : indexes) {
          size_t m = 0;
          const auto id = get<uint16_t>(mi.body, m);
          EXPECT_EQ(index_at[id], mi.offset);
          const auto entries = get<uint32_t>(mi.body, m) / 16;
          for (size_t e = 0; e < entries; ++e) {
            const auto time = get<uint64_t>(mi.body, m), offset = get<uint64_t>(mi.body, m);
            const auto msg = records(inner, offset, inner.size()).at(0);
            ++p.indexed;
            size_t k = 0;
            EXPECT_EQ(msg.op, 0x05);
            EXPECT_EQ(get<uint16_t>(msg.body, k), id);
            k += 4;
            EXPECT_EQ(get<uint64_t>(msg.body, k), time);
          }
        }
      }
    }
  }
  return p;
}

class McapWriterTest : public ::testing::TestWithParam<McapCompression> {};

TEST_P(McapWriterTest, SummaryStatisticsAndIndexesPointAtTheirRecords) {
  const std::string path = testing::temp_dir("mcap_indexed") + "/rec.mcap";
  Topics t;
  McapWriter w(path, t.list, {GetParam(), 256});
  for (int i = 0; i < 300; ++i) w.write(message(t, i));
  EXPECT_TRUE(fs::exists(McapWriter::partial_path(path)));
  EXPECT_FALSE(fs::exists(path));
  w.finish();
  EXPECT_FALSE(fs::exists(McapWriter::partial_path(path)));
  const Parsed p = parse_indexed(file_bytes(path));
  EXPECT_EQ(p.messages, 300u);
  EXPECT_EQ(p.schemas, 2u);  // /a and /a2 share theirs
  EXPECT_EQ(p.channels, 3u);
  EXPECT_GT(p.chunks, 10u);
  EXPECT_EQ(p.chunks, w.chunk_count());
  EXPECT_EQ(p.chunk_indexes, p.chunks);
  EXPECT_EQ(p.indexed, 300u);
  EXPECT_EQ(p.channel_counts, (std::map<uint16_t, uint64_t>{{1, 100}, {2, 100}, {3, 100}}));
}

INSTANTIATE_TEST_SUITE_P(Compression, McapWriterTest,
                         ::testing::Values(McapCompression::None, McapCompression::Lz4, McapCompression::Zstd),
                         [](const auto& info) { return std::string(mcap_compression_name(info.param)); });

TEST(McapWriter, PartialFileHoldsWholeRecordsBetweenWrites) {
  const std::string path = testing::temp_dir("mcap_partial") + "/rec.mcap";
  Topics t;
  McapWriter w(path, t.list, {McapCompression::None, 100});
  for (int i = 0; i < 40; ++i) w.write(message(t, i));
  const std::string b = file_bytes(McapWriter::partial_path(path));
  const auto all = records(b, 8, b.size());
  ASSERT_FALSE(all.empty());
  EXPECT_EQ(all[0].op, 0x01);  // header, then schemas and channels before any chunk
  size_t chunks = 0;
  for (const auto& r : all) chunks += r.op == 0x06;
  EXPECT_EQ(chunks, w.chunk_count());
  EXPECT_GT(chunks, 3u);
  EXPECT_EQ(all.back().op, 0x07);  // a chunk's message indexes
}

TEST(McapWriter, ResumedFromACheckpointEqualsAnUninterruptedFile) {
  const std::string dir = testing::temp_dir("mcap_resume");
  Topics t;
  const McapWriterOptions o{McapCompression::Zstd, 300};
  std::string reference;
  {
    McapWriter w(dir + "/ref.mcap", t.list, o);
    std::ostringstream ignored;
    for (int i = 0; i < 50; ++i) w.write(message(t, i));
    w.save(ignored);  // a checkpoint closes the open chunk: the same chunks in both files
    for (int i = 50; i < 90; ++i) w.write(message(t, i));
    w.finish();
    reference = file_bytes(dir + "/ref.mcap");
  }
  std::string state;
  {
    McapWriter w(dir + "/rec.mcap", t.list, o);
    for (int i = 0; i < 50; ++i) w.write(message(t, i));
    std::ostringstream out;
    w.save(out);
    state = out.str();
    for (int i = 50; i < 70; ++i) w.write(message(t, i));  // then killed: no summary
  }
  std::istringstream in(state);
  McapWriter w(dir + "/rec.mcap", t.list, o, in);
  for (int i = 50; i < 90; ++i) w.write(message(t, i));
  w.finish();
  EXPECT_EQ(file_bytes(dir + "/rec.mcap"), reference);
}

TEST(McapWriter, PartialNameKeepsTheExtension) {
  EXPECT_EQ(McapWriter::partial_path("a/run.mcap"), "a/run.partial.mcap");
  EXPECT_EQ(McapWriter::partial_path("a/run"), "a/run.partial");
}

}  // namespace
}  // namespace longstream::io
