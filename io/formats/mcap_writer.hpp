#pragma once
// An MCAP file (mcap.dev/spec, version 0; the ROS 2 bag storage's default) written as the
// messages come: the magic, a header (profile "ros2"), every schema and channel up front,
// then chunks of messages (none, lz4 or zstd compression), each followed by its message
// indexes; finish() adds the data end, the summary (schemas, channels, statistics, chunk
// indexes), the summary offsets and the footer, so readers seek without a scan.
//
//   McapWriter mcap("run.mcap", topics, {McapCompression::Zstd});
//   mcap.write(message);   // one RosMessage; the open chunk goes out when it is full
//   mcap.finish();         // the summary; renamed from run.partial.mcap to run.mcap
//
// No torn files (docs/outputs.md): until finish() the file is PATH's partial name
// (partial_path), which holds whole chunks only between writes, so after kill -9 a reader
// gets every message up to the last complete chunk (a write that fails is cut back to the
// last whole chunk before WriteFailed). Memory is the open chunk plus ~100 bytes a chunk.
// save() / restore() continue the file after a kill from a checkpoint (the chunks after
// it are cut off and written again).
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include "io/formats/ros_message.hpp"

namespace longstream::io {

enum class McapCompression { None, Lz4, Zstd };
const char* mcap_compression_name(McapCompression c);  // "none", "lz4", "zstd"

struct McapWriterOptions {
  McapCompression compression = McapCompression::Zstd;
  size_t chunk_size = 1 << 20;  // uncompressed bytes a chunk collects before it is written
};

class McapWriter {
 public:
  // Creates partial_path(path) (replacing one a kill left) and writes the header, the
  // schemas and channels of `topics` (channel ids in their order; the pointers must stay
  // valid). Throws WriteFailed.
  McapWriter(std::string path, const std::vector<RosTopic>& topics, McapWriterOptions options);
  // Continues the partial file of a killed writer from what save() wrote, with the same
  // path, topics and options.
  McapWriter(std::string path, const std::vector<RosTopic>& topics, McapWriterOptions options, std::istream& state);
  ~McapWriter();
  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  void write(const RosMessage& message);  // message.topic must be one of `topics`
  // The open chunk to the file (fsynced with `sync`).
  void flush_chunk(bool sync = false);
  // Flushes and fsyncs the open chunk, then records where the file stands.
  void save(std::ostream& state);
  // The last chunk, the summary and footer; fsync; renamed to `path`.
  void finish();

  static std::string partial_path(const std::string& path);  // a.mcap -> a.partial.mcap, else a.partial
  const std::string& path() const { return path_; }
  uint64_t message_count() const { return message_count_; }
  uint64_t chunk_count() const { return chunk_count_; }

 private:
  void open_file(bool create);
  void write_out(const std::string& bytes);
  std::string path_, partial_;
  std::vector<const RosTopic*> topics_;
  McapWriterOptions options_;
  int fd_ = -1;
  uint64_t offset_ = 0;     // bytes in the file
  uint32_t data_crc_ = 0;   // CRC-32 of the data section so far
  // The open chunk: its records, and per channel (log time, offset in the records).
  std::string chunk_;
  std::vector<std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  // For the summary.
  std::string chunk_indexes_;           // the ChunkIndex records, encoded
  std::vector<uint64_t> channel_counts_;
  uint64_t message_count_ = 0, chunk_count_ = 0;
  uint64_t start_time_ = 0, end_time_ = 0;
};

}  // namespace longstream::io
