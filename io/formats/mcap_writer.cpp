#include "io/formats/mcap_writer.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>

#include <lz4frame.h>
#include <zstd.h>

#include "io/formats/file_write.hpp"
#include "io/formats/writer_state.hpp"

namespace longstream::io {
namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";  // 8 bytes
enum Op : uint8_t {
  kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
  kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B, kSummaryOffset = 0x0E, kDataEnd = 0x0F,
};

uint32_t crc32_update(uint32_t crc, const void* data, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  const auto* p = static_cast<const uint8_t*>(data);
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

// Little-endian record fields (the host is little-endian).
struct Bytes {
  std::string b;
  template <typename T>
  Bytes& put(T v) {
    b.append(reinterpret_cast<const char*>(&v), sizeof v);
    return *this;
  }
  Bytes& str(std::string_view s) {
    put<uint32_t>(uint32_t(s.size()));
    b.append(s);
    return *this;
  }
  Bytes& raw(std::string_view s) {
    b.append(s);
    return *this;
  }
};

std::string record(Op op, const std::string& content) {
  Bytes r;
  r.put<uint8_t>(op).put<uint64_t>(content.size()).raw(content);
  return std::move(r.b);
}

std::string compress(McapCompression c, const std::string& in) {
  std::string out;
  if (c == McapCompression::Lz4) {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4: ") + LZ4F_getErrorName(n));
    out.resize(n);
  } else if (c == McapCompression::Zstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 3);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
  } else {
    out = in;
  }
  return out;
}

const char* compression_field(McapCompression c) {
  return c == McapCompression::None ? "" : mcap_compression_name(c);
}

// Schema ids from 1, one per distinct schema; channel ids from 1, one per topic.
struct Ids {
  std::vector<const RosSchema*> schemas;
  std::vector<uint16_t> channel_schema;
};
Ids ids(const std::vector<const RosTopic*>& topics) {
  Ids out;
  for (const RosTopic* t : topics) {
    size_t i = 0;
    while (i < out.schemas.size() && out.schemas[i] != t->schema) ++i;
    if (i == out.schemas.size()) out.schemas.push_back(t->schema);
    out.channel_schema.push_back(uint16_t(i + 1));
  }
  return out;
}

std::string schema_records(const std::vector<const RosTopic*>& topics) {
  const Ids id = ids(topics);
  std::string out;
  for (size_t i = 0; i < id.schemas.size(); ++i) {
    Bytes s;
    s.put<uint16_t>(uint16_t(i + 1)).str(id.schemas[i]->name).str("ros2msg").str(id.schemas[i]->definition);
    out += record(kSchema, s.b);
  }
  return out;
}

std::string channel_records(const std::vector<const RosTopic*>& topics) {
  const Ids id = ids(topics);
  std::string out;
  for (size_t c = 0; c < topics.size(); ++c) {
    Bytes ch;
    ch.put<uint16_t>(uint16_t(c + 1)).put<uint16_t>(id.channel_schema[c]).str(topics[c]->topic).str("cdr");
    ch.put<uint32_t>(0);  // metadata: an empty map
    out += record(kChannel, ch.b);
  }
  return out;
}

}  // namespace

const char* mcap_compression_name(McapCompression c) {
  switch (c) {
    case McapCompression::None: return "none";
    case McapCompression::Lz4: return "lz4";
    case McapCompression::Zstd: return "zstd";
  }
  return "?";
}

std::string McapWriter::partial_path(const std::string& path) {
  const std::string ext = ".mcap";
  if (path.size() > ext.size() && path.compare(path.size() - ext.size(), ext.size(), ext) == 0)
    return path.substr(0, path.size() - ext.size()) + ".partial.mcap";
  return path + ".partial";
}

McapWriter::McapWriter(std::string path, const std::vector<RosTopic>& topics, McapWriterOptions options)
    : path_(std::move(path)), partial_(partial_path(path_)), options_(options) {
  for (const RosTopic& t : topics) topics_.push_back(&t);
  if (topics_.size() >= 0xffff) throw std::invalid_argument("MCAP: too many topics");
  chunk_index_.resize(topics_.size());
  channel_counts_.assign(topics_.size(), 0);
  open_file(true);
  Bytes header;
  header.str("ros2").str("longstream-vk");
  write_out(std::string(kMagic, 8) + record(kHeader, header.b) + schema_records(topics_) + channel_records(topics_));
}

McapWriter::McapWriter(std::string path, const std::vector<RosTopic>& topics, McapWriterOptions options,
                       std::istream& state)
    : path_(std::move(path)), partial_(partial_path(path_)), options_(options) {
  for (const RosTopic& t : topics) topics_.push_back(&t);
  chunk_index_.resize(topics_.size());
  StateIn in(state);
  in.tag("MCAP");
  offset_ = in.get<uint64_t>();
  data_crc_ = in.get<uint32_t>();
  channel_counts_ = in.vec<uint64_t>();
  message_count_ = in.get<uint64_t>();
  chunk_count_ = in.get<uint64_t>();
  start_time_ = in.get<uint64_t>();
  end_time_ = in.get<uint64_t>();
  chunk_indexes_ = in.str();
  if (channel_counts_.size() != topics_.size())
    throw std::runtime_error("cannot resume " + partial_ + ": the checkpoint has other topics");
  open_file(false);
}

McapWriter::~McapWriter() {
  if (fd_ >= 0) ::close(fd_);  // a writer not finished leaves its partial file, readable to its last chunk
}

void McapWriter::open_file(bool create) {
  do {
    fd_ = ::open(partial_.c_str(), O_WRONLY | O_CLOEXEC | (create ? O_CREAT | O_TRUNC : 0), 0666);
  } while (fd_ < 0 && errno == EINTR);
  if (fd_ < 0) throw WriteFailed(partial_, errno);
  if (create) return;
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw WriteFailed(partial_, errno);
  if (uint64_t(st.st_size) < offset_)
    throw std::runtime_error(partial_ + " holds " + std::to_string(st.st_size) + " bytes, fewer than the " +
                             std::to_string(offset_) + " the checkpoint recorded");
  if (::ftruncate(fd_, off_t(offset_)) != 0 || ::lseek(fd_, off_t(offset_), SEEK_SET) < 0)
    throw WriteFailed(partial_, errno);
}

void McapWriter::write_out(const std::string& bytes) {
  if (fd_ < 0) throw std::logic_error("McapWriter: write after finish");
  if (const int error = write_fully(fd_, bytes.data(), bytes.size())) {
    // Part of it may be out: back to the last whole record group.
    (void)!::ftruncate(fd_, off_t(offset_));
    (void)::lseek(fd_, off_t(offset_), SEEK_SET);
    throw WriteFailed(partial_, error);
  }
  offset_ += bytes.size();
  data_crc_ = crc32_update(data_crc_, bytes.data(), bytes.size());
}

void McapWriter::write(const RosMessage& m) {
  size_t c = 0;
  while (c < topics_.size() && topics_[c] != m.topic) ++c;
  if (c == topics_.size()) throw std::invalid_argument("MCAP: a message of a topic that was not given");
  if (chunk_.empty()) chunk_start_ = chunk_end_ = m.stamp_ns;
  chunk_start_ = std::min(chunk_start_, m.stamp_ns);
  chunk_end_ = std::max(chunk_end_, m.stamp_ns);
  if (message_count_ == 0) start_time_ = end_time_ = m.stamp_ns;
  start_time_ = std::min(start_time_, m.stamp_ns);
  end_time_ = std::max(end_time_, m.stamp_ns);
  chunk_index_[c].push_back({m.stamp_ns, chunk_.size()});
  Bytes msg;
  msg.put<uint16_t>(uint16_t(c + 1)).put<uint32_t>(uint32_t(channel_counts_[c]));
  msg.put<uint64_t>(m.stamp_ns).put<uint64_t>(m.stamp_ns);  // log and publish time: the stamp
  msg.raw(std::string_view(reinterpret_cast<const char*>(m.cdr.data()), m.cdr.size()));
  chunk_ += record(kMessage, msg.b);
  ++channel_counts_[c];
  ++message_count_;
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void McapWriter::flush_chunk(bool sync) {
  if (!chunk_.empty()) {
    const std::string data = compress(options_.compression, chunk_);
    Bytes chunk;
    chunk.put<uint64_t>(chunk_start_).put<uint64_t>(chunk_end_).put<uint64_t>(chunk_.size());
    chunk.put<uint32_t>(crc32_update(0, chunk_.data(), chunk_.size())).str(compression_field(options_.compression));
    chunk.put<uint64_t>(data.size()).raw(data);
    std::string out = record(kChunk, chunk.b);
    const uint64_t chunk_offset = offset_, chunk_length = out.size();
    Bytes offsets;  // the chunk index's map: channel id -> its message index record's offset
    for (size_t c = 0; c < topics_.size(); ++c) {
      if (chunk_index_[c].empty()) continue;
      offsets.put<uint16_t>(uint16_t(c + 1)).put<uint64_t>(offset_ + out.size());
      Bytes index;
      index.put<uint16_t>(uint16_t(c + 1)).put<uint32_t>(uint32_t(chunk_index_[c].size() * 16));
      for (auto [time, at] : chunk_index_[c]) index.put<uint64_t>(time).put<uint64_t>(at);
      out += record(kMessageIndex, index.b);
    }
    Bytes ci;
    ci.put<uint64_t>(chunk_start_).put<uint64_t>(chunk_end_).put<uint64_t>(chunk_offset).put<uint64_t>(chunk_length);
    ci.put<uint32_t>(uint32_t(offsets.b.size())).raw(offsets.b);
    ci.put<uint64_t>(out.size() - chunk_length).str(compression_field(options_.compression));
    ci.put<uint64_t>(data.size()).put<uint64_t>(chunk_.size());
    write_out(out);
    chunk_indexes_ += record(kChunkIndex, ci.b);
    ++chunk_count_;
    chunk_.clear();
    for (auto& entries : chunk_index_) entries.clear();
  }
  if (sync && ::fsync(fd_) != 0) throw WriteFailed(partial_, errno);
}

void McapWriter::save(std::ostream& state) {
  flush_chunk(true);
  StateOut out(state);
  out.tag("MCAP");
  out.put<uint64_t>(offset_);
  out.put<uint32_t>(data_crc_);
  out.vec(channel_counts_);
  out.put<uint64_t>(message_count_);
  out.put<uint64_t>(chunk_count_);
  out.put<uint64_t>(start_time_);
  out.put<uint64_t>(end_time_);
  out.str(chunk_indexes_);
}

void McapWriter::finish() {
  flush_chunk();
  Bytes end;
  end.put<uint32_t>(data_crc_);  // of everything from the magic to here
  write_out(record(kDataEnd, end.b));
  const uint64_t summary_start = offset_;
  const Ids id = ids(topics_);
  Bytes stats;
  stats.put<uint64_t>(message_count_).put<uint16_t>(uint16_t(id.schemas.size())).put<uint32_t>(uint32_t(topics_.size()));
  stats.put<uint32_t>(0).put<uint32_t>(0).put<uint32_t>(uint32_t(chunk_count_));  // attachments, metadata, chunks
  stats.put<uint64_t>(start_time_).put<uint64_t>(end_time_);
  Bytes counts;
  for (size_t c = 0; c < topics_.size(); ++c) counts.put<uint16_t>(uint16_t(c + 1)).put<uint64_t>(channel_counts_[c]);
  stats.put<uint32_t>(uint32_t(counts.b.size())).raw(counts.b);
  const std::string statistics = record(kStatistics, stats.b);

  std::string summary, offsets;
  auto group = [&](Op op, const std::string& records) {
    if (records.empty()) return;
    Bytes so;
    so.put<uint8_t>(op).put<uint64_t>(summary_start + summary.size()).put<uint64_t>(records.size());
    offsets += record(kSummaryOffset, so.b);
    summary += records;
  };
  group(kSchema, schema_records(topics_));
  group(kChannel, channel_records(topics_));
  group(kStatistics, statistics);
  group(kChunkIndex, chunk_indexes_);
  const uint64_t summary_offset_start = summary_start + summary.size();
  Bytes footer;
  footer.put<uint8_t>(kFooter).put<uint64_t>(20).put<uint64_t>(summary_start).put<uint64_t>(summary_offset_start);
  const std::string crc_span = summary + offsets + footer.b;
  footer.put<uint32_t>(crc32_update(0, crc_span.data(), crc_span.size()));
  write_out(summary + offsets + footer.b + std::string(kMagic, 8));
  if (::fsync(fd_) != 0) throw WriteFailed(partial_, errno);
  ::close(fd_);
  fd_ = -1;
  if (std::rename(partial_.c_str(), path_.c_str()) != 0) throw WriteFailed(path_, errno);
  sync_parent_folder(path_);
}

}  // namespace longstream::io
