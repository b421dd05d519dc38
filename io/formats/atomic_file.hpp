#pragma once
// A whole output file (per-frame npy/PLY/PNG, merged clouds, summary.json, COLMAP files,
// plots, GLB) written so that nobody, not even after a kill -9 or a power cut, finds part
// of it under its name: the bytes go to "<path>.partial" in the same folder, commit()
// fsyncs it, renames it over `path` and fsyncs the folder. Dropped without commit() (an
// exception, a failed write) the partial file is removed.
//
//   AtomicFile f(path);
//   f.write(header);  f.stream() << text;   // the same bytes, in order
//   f.commit();                              // throws WriteFailed; nothing under `path` before
//
// Every write error (ENOSPC, EIO, a read-only folder) is a WriteFailed naming `path`.
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace longstream::io {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);  // creates <path>.partial; throws WriteFailed
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(const void* data, size_t size);  // throws WriteFailed
  void write(std::string_view bytes) { write(bytes.data(), bytes.size()); }
  // For text writers and libraries that take a stream; an error there shows at commit().
  std::ostream& stream();
  void commit();
  // Throws the WriteFailed of an earlier write through stream(), if one failed.
  void check() const;

  const std::string& path() const { return path_; }
  static std::string partial_path(const std::string& path) { return path + ".partial"; }

 private:
  friend class AtomicFileBuffer;
  bool put(const char* data, size_t size);  // false once a write failed (error_ says why)
  bool flush_buffer();

  std::string path_, partial_;
  int fd_ = -1;
  int error_ = 0;
  std::vector<char> buffer_;
  std::unique_ptr<std::streambuf> streambuf_;
  std::unique_ptr<std::ostream> stream_;
};

// `bytes` as the whole content of `path`, through an AtomicFile.
void write_file_atomically(const std::string& path, std::string_view bytes);

// Removes every file under `folder` (recursively) whose name holds ".partial": what a kill
// left of the files being written (AtomicFile's, a video's open segment). For a resume;
// `keep`: partial files the resume continues (an MCAP recording's).
void remove_partial_files(const std::string& folder, const std::vector<std::string>& keep = {});

}  // namespace longstream::io
