#pragma once
// Strict, memory-mapped safetensors reader and a writer.
//
// The reader validates the whole header before anything is used: header length
// against the file size, well-formed JSON, known dtypes, shape x element size equal
// to each byte range, ranges inside the data block and not overlapping. Any problem
// throws SafetensorsError with a one-line message naming the file and the problem.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace longstream::weights {

class SafetensorsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class DType { F64, F32, F16, BF16, I64, I32, I16, I8, U8, BOOL };

const char* dtype_name(DType dtype);  // "F32", ...
size_t dtype_size(DType dtype);

struct TensorView {
  std::string name;
  DType dtype = DType::F32;
  std::vector<int64_t> shape;
  const uint8_t* data = nullptr;  // points into the mapped file
  size_t nbytes = 0;
  size_t numel() const;
};

class SafetensorsFile {
 public:
  // Maps and validates `path`. Throws SafetensorsError on any problem.
  static SafetensorsFile open(const std::string& path);
  // Validates an in-memory image (used by the fuzzer and tests); `bytes` must outlive it.
  static SafetensorsFile from_memory(const uint8_t* bytes, size_t size, std::string label);

  SafetensorsFile(SafetensorsFile&&) noexcept;
  SafetensorsFile& operator=(SafetensorsFile&&) noexcept;
  ~SafetensorsFile();

  const std::string& path() const;
  bool has(const std::string& name) const;
  // Throws SafetensorsError naming the key when absent.
  const TensorView& tensor(const std::string& name) const;
  const std::vector<TensorView>& tensors() const;  // in header order
  const std::map<std::string, std::string>& metadata() const;

  // Converted copies (F64/F32/F16/BF16/integers -> float or double).
  std::vector<float> to_f32(const std::string& name) const;
  std::vector<double> to_f64(const std::string& name) const;

 private:
  struct Impl;
  explicit SafetensorsFile(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Writes a safetensors file. Tensors are stored in the order they were added.
class SafetensorsWriter {
 public:
  void add(const std::string& name, DType dtype, std::vector<int64_t> shape,
           const void* data, size_t nbytes);
  void set_metadata(const std::string& key, const std::string& value);
  // Refuses to replace an existing file unless `overwrite`; writes to a temporary
  // file in the same folder and renames it, so a failed write leaves nothing behind.
  void write(const std::string& path, bool overwrite) const;

 private:
  struct Entry {
    std::string name;
    DType dtype;
    std::vector<int64_t> shape;
    std::vector<uint8_t> bytes;
  };
  std::vector<Entry> entries_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace longstream::weights
