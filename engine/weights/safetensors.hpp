#pragma once
// Strict, memory-mapped safetensors reader and a writer.
//
// The reader validates the whole header before anything is used: header length
// against the file size, well-formed JSON, known dtypes, shape x element size equal
// to each byte range, ranges inside the data block and not overlapping. Any problem
// throws SafetensorsError with a one-line message naming the file and the problem.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace longstream::weights {

class SafetensorsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class DType { F64, F32, F16, BF16, I64, I32, I16, I8, U8, BOOL };

const char* dtype_name(DType dtype);  // "F32", ...
size_t dtype_size(DType dtype);
// The dtype named `name` ("F32", ...), or nothing for a name this reader does not know.
std::optional<DType> dtype_from_name(std::string_view name);

struct TensorView {
  std::string name;
  DType dtype = DType::F32;
  std::vector<int64_t> shape;
  const uint8_t* data = nullptr;  // points into the mapped file; may be unaligned
  size_t nbytes = 0;
  size_t numel() const;
};

// Element-wise conversion of a tensor's data into `out` (out.size() must be numel()).
// F64/F32/F16/BF16 and the integer/bool dtypes are accepted; throws SafetensorsError
// on a size mismatch. Unaligned data is handled.
void copy_as_f32(const TensorView& tensor, std::span<float> out);
void copy_as_f16(const TensorView& tensor, std::span<uint16_t> out);  // IEEE half bits, RNE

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
  // Copies `data`; nbytes must equal numel x element size. Throws SafetensorsError on
  // a duplicate or empty name, a negative dimension or a size mismatch.
  void add(const std::string& name, DType dtype, std::vector<int64_t> shape,
           const void* data, size_t nbytes);
  // Like add(), but the bytes are produced only while write() runs, one tensor at a
  // time, so a multi-GB file never has to be held in memory. `produce` fills exactly
  // numel x element size bytes at `dst`.
  using Producer = std::function<void(uint8_t* dst, size_t nbytes)>;
  void add_deferred(const std::string& name, DType dtype, std::vector<int64_t> shape,
                    Producer produce);
  void set_metadata(const std::string& key, const std::string& value);
  size_t tensor_count() const { return entries_.size(); }
  uint64_t data_bytes() const;  // total size of the data block
  // Refuses to replace an existing file unless `overwrite`; writes to a temporary
  // file in the same folder and renames it, so a failed write leaves nothing behind.
  void write(const std::string& path, bool overwrite) const;

 private:
  struct Entry {
    std::string name;
    DType dtype;
    std::vector<int64_t> shape;
    std::vector<uint8_t> bytes;  // empty when `produce` is set
    size_t nbytes = 0;
    Producer produce;
  };
  size_t checked_nbytes(const std::string& name, DType dtype, const std::vector<int64_t>& shape) const;
  std::vector<Entry> entries_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace longstream::weights
