// Safetensors reader: every byte of the header is validated before any tensor is
// exposed, and every range is checked against the mapped size, so truncated or
// hostile files produce one-line errors instead of out-of-bounds reads.
#include "engine/weights/safetensors.hpp"

#include <algorithm>
#include <cstring>
#include <nlohmann/json.hpp>
#include <numeric>
#include <unordered_map>

#include "engine/weights/mapped_file.hpp"
#include "numeric/float16.hpp"

namespace longstream::weights {

namespace {

using Json = nlohmann::ordered_json;

// Real headers are small; the cap keeps a hostile length from making us parse
// gigabytes (the reference implementation uses the same 100 MB bound).
constexpr uint64_t kMaxHeaderBytes = 100ull << 20;
// Root object -> tensor entry -> shape array: nothing legitimate nests deeper.
constexpr int kMaxJsonDepth = 3;
constexpr size_t kMaxRank = 32;

struct DTypeInfo {
  DType dtype;
  const char* name;
  size_t size;
};

constexpr DTypeInfo kDTypes[] = {
    {DType::F64, "F64", 8}, {DType::F32, "F32", 4}, {DType::F16, "F16", 2},
    {DType::BF16, "BF16", 2}, {DType::I64, "I64", 8}, {DType::I32, "I32", 4},
    {DType::I16, "I16", 2}, {DType::I8, "I8", 1}, {DType::U8, "U8", 1},
    {DType::BOOL, "BOOL", 1},
};

// Printable, single-line excerpt of untrusted text for error messages.
std::string excerpt(std::string_view text) {
  std::string out = "'";
  for (size_t i = 0; i < text.size() && i < 80; ++i) {
    unsigned char c = static_cast<unsigned char>(text[i]);
    out += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
  }
  if (text.size() > 80) out += "...";
  return out + "'";
}

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

// Deepest nesting of arrays/objects outside string literals. Run before the JSON
// parser so that pathological nesting is rejected without building a deep tree.
int json_nesting_depth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if (c == ']' || c == '}') --depth;
  }
  return deepest;
}

size_t count_object_keys(const Json& j) {
  size_t n = 0;
  if (j.is_object()) n += j.size();
  if (j.is_structured())
    for (const auto& child : j) n += count_object_keys(child);
  return n;
}

uint64_t read_le64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

template <typename T>
T load(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// Reads element i of any supported dtype as double (exact for every float dtype).
double element_as_f64(const TensorView& t, size_t i) {
  const uint8_t* p = t.data + i * dtype_size(t.dtype);
  switch (t.dtype) {
    case DType::F64: return load<double>(p);
    case DType::F32: return load<float>(p);
    case DType::F16: return numeric::half_to_float(load<uint16_t>(p));
    case DType::BF16: return numeric::bfloat16_to_float(load<uint16_t>(p));
    case DType::I64: return static_cast<double>(load<int64_t>(p));
    case DType::I32: return load<int32_t>(p);
    case DType::I16: return load<int16_t>(p);
    case DType::I8: return load<int8_t>(p);
    case DType::U8: return *p;
    case DType::BOOL: return *p != 0 ? 1.0 : 0.0;
  }
  return 0;
}

void check_out_size(const TensorView& t, size_t out_size) {
  if (out_size != t.numel())
    throw SafetensorsError("tensor '" + t.name + "' has " + std::to_string(t.numel()) +
                           " elements, destination holds " + std::to_string(out_size));
}

}  // namespace

const char* dtype_name(DType dtype) {
  for (const auto& d : kDTypes)
    if (d.dtype == dtype) return d.name;
  return "?";
}

size_t dtype_size(DType dtype) {
  for (const auto& d : kDTypes)
    if (d.dtype == dtype) return d.size;
  return 0;
}

std::optional<DType> dtype_from_name(std::string_view name) {
  for (const auto& d : kDTypes)
    if (name == d.name) return d.dtype;
  return std::nullopt;
}

size_t TensorView::numel() const {
  size_t n = 1;
  for (int64_t d : shape) n *= static_cast<size_t>(d);
  return n;
}

void copy_as_f32(const TensorView& t, std::span<float> out) {
  check_out_size(t, out.size());
  if (t.dtype == DType::F32) {
    if (t.nbytes) std::memcpy(out.data(), t.data, t.nbytes);  // an empty span's data() may be null
    return;
  }
  if (t.dtype == DType::F16) {
    for (size_t i = 0; i < out.size(); ++i) out[i] = numeric::half_to_float(load<uint16_t>(t.data + 2 * i));
    return;
  }
  for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<float>(element_as_f64(t, i));
}

void copy_as_f16(const TensorView& t, std::span<uint16_t> out) {
  check_out_size(t, out.size());
  if (t.dtype == DType::F16) {
    if (t.nbytes) std::memcpy(out.data(), t.data, t.nbytes);
    return;
  }
  if (t.dtype == DType::F32) {
    for (size_t i = 0; i < out.size(); ++i) out[i] = numeric::float_to_half(load<float>(t.data + 4 * i));
    return;
  }
  for (size_t i = 0; i < out.size(); ++i) out[i] = numeric::float_to_half(static_cast<float>(element_as_f64(t, i)));
}

struct SafetensorsFile::Impl {
  std::string label;
  MappedFile map;  // empty for in-memory images
  const uint8_t* bytes = nullptr;
  size_t size = 0;
  std::vector<TensorView> tensors;
  std::unordered_map<std::string, size_t> index;
  std::map<std::string, std::string> metadata;

  [[noreturn]] void fail(const std::string& problem) const {
    throw SafetensorsError(label + ": " + one_line(problem));
  }
  void parse();
  void parse_metadata(const Json& value);
  TensorView parse_entry(const std::string& name, const Json& value, uint64_t data_size,
                         const uint8_t* data_block, uint64_t& begin_out) const;
};

void SafetensorsFile::Impl::parse() {
  if (size < 8)
    fail("file is " + std::to_string(size) + " bytes, too short for the 8-byte header length");
  const uint64_t header_len = read_le64(bytes);
  if (header_len == 0) fail("header length is 0");
  if (header_len > size - 8)
    fail("header length " + std::to_string(header_len) + " exceeds the " + std::to_string(size - 8) +
         " bytes that follow it (truncated or not a safetensors file)");
  if (header_len > kMaxHeaderBytes)
    fail("header length " + std::to_string(header_len) + " exceeds the 100 MiB limit");

  std::string_view text(reinterpret_cast<const char*>(bytes + 8), static_cast<size_t>(header_len));
  if (json_nesting_depth(text) > kMaxJsonDepth) fail("header JSON is nested deeper than a safetensors header can be");

  size_t key_events = 0;
  Json::parser_callback_t count_keys = [&key_events](int, nlohmann::detail::parse_event_t event, Json&) {
    if (event == nlohmann::detail::parse_event_t::key) ++key_events;
    return true;
  };
  Json header;
  try {
    header = Json::parse(text.begin(), text.end(), count_keys);
  } catch (const nlohmann::json::exception& e) {
    fail(std::string("header is not valid JSON: ") + e.what());
  }
  if (!header.is_object()) fail("header JSON is not an object");
  if (count_object_keys(header) != key_events) fail("header JSON has duplicate keys");

  const uint64_t data_offset = 8 + header_len;
  const uint64_t data_size = size - data_offset;
  const uint8_t* data_block = bytes + data_offset;

  std::vector<uint64_t> begins;
  for (auto it = header.begin(); it != header.end(); ++it) {
    if (it.key() == "__metadata__") {
      parse_metadata(it.value());
      continue;
    }
    uint64_t begin = 0;
    tensors.push_back(parse_entry(it.key(), it.value(), data_size, data_block, begin));
    begins.push_back(begin);
  }

  // Overlap check on the non-empty ranges, in file order.
  std::vector<size_t> order(tensors.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return begins[a] < begins[b]; });
  const TensorView* prev = nullptr;
  uint64_t prev_end = 0;
  for (size_t i : order) {
    if (tensors[i].nbytes == 0) continue;
    if (prev && begins[i] < prev_end)
      fail("byte ranges of tensors '" + prev->name + "' and '" + tensors[i].name + "' overlap");
    prev = &tensors[i];
    prev_end = begins[i] + tensors[i].nbytes;
  }
  for (size_t i = 0; i < tensors.size(); ++i) index.emplace(tensors[i].name, i);
}

void SafetensorsFile::Impl::parse_metadata(const Json& value) {
  if (!value.is_object()) fail("__metadata__ is not an object");
  for (auto it = value.begin(); it != value.end(); ++it) {
    if (!it.value().is_string()) fail("__metadata__ entry " + excerpt(it.key()) + " is not a string");
    metadata.emplace(it.key(), it.value().get<std::string>());
  }
}

TensorView SafetensorsFile::Impl::parse_entry(const std::string& name, const Json& value,
                                              uint64_t data_size, const uint8_t* data_block,
                                              uint64_t& begin_out) const {
  const std::string what = "tensor " + excerpt(name);
  if (name.empty()) fail("a tensor has an empty name");
  if (!value.is_object()) fail(what + " entry is not an object");
  for (auto it = value.begin(); it != value.end(); ++it)
    if (it.key() != "dtype" && it.key() != "shape" && it.key() != "data_offsets")
      fail(what + " has an unexpected field " + excerpt(it.key()));
  for (const char* field : {"dtype", "shape", "data_offsets"})
    if (!value.contains(field)) fail(what + " has no '" + field + "'");

  TensorView t;
  t.name = name;
  const Json& dtype = value["dtype"];
  if (!dtype.is_string()) fail(what + ": dtype is not a string");
  auto parsed = dtype_from_name(dtype.get_ref<const std::string&>());
  if (!parsed) fail(what + " has unknown dtype " + excerpt(dtype.get_ref<const std::string&>()));
  t.dtype = *parsed;

  const Json& shape = value["shape"];
  if (!shape.is_array()) fail(what + ": shape is not an array");
  if (shape.size() > kMaxRank) fail(what + " has rank " + std::to_string(shape.size()) + " (more than 32)");
  // Element count with an overflow guard: anything above 2^62 bytes cannot fit a file.
  constexpr uint64_t kLimit = 1ull << 62;
  uint64_t bytes_needed = dtype_size(t.dtype);
  for (const auto& d : shape) {
    if (!d.is_number_unsigned()) fail(what + ": shape entries must be non-negative integers, got " + d.dump());
    uint64_t dim = d.get<uint64_t>();
    if (dim != 0 && bytes_needed > kLimit / dim) fail(what + ": shape is too large");
    bytes_needed *= dim;
    t.shape.push_back(static_cast<int64_t>(dim));
  }

  const Json& offsets = value["data_offsets"];
  if (!offsets.is_array() || offsets.size() != 2 || !offsets[0].is_number_unsigned() ||
      !offsets[1].is_number_unsigned())
    fail(what + ": data_offsets must be two non-negative integers, got " + offsets.dump());
  const uint64_t begin = offsets[0].get<uint64_t>(), end = offsets[1].get<uint64_t>();
  if (end < begin) fail(what + ": data_offsets end " + std::to_string(end) + " is before begin " + std::to_string(begin));
  if (end > data_size)
    fail(what + ": byte range [" + std::to_string(begin) + ", " + std::to_string(end) +
         ") lies outside the " + std::to_string(data_size) + "-byte data block");
  if (end - begin != bytes_needed)
    fail(what + ": shape needs " + std::to_string(bytes_needed) + " bytes of " + dtype_name(t.dtype) +
         " but data_offsets span " + std::to_string(end - begin));
  t.data = data_block + begin;
  t.nbytes = static_cast<size_t>(bytes_needed);
  begin_out = begin;
  return t;
}

SafetensorsFile SafetensorsFile::open(const std::string& path) {
  auto impl = std::make_unique<Impl>();
  impl->label = path;
  try {
    impl->map = MappedFile(path);
  } catch (const MappedFileError& e) {
    throw SafetensorsError(e.what());
  }
  impl->bytes = impl->map.data();
  impl->size = impl->map.size();
  impl->parse();
  return SafetensorsFile(std::move(impl));
}

SafetensorsFile SafetensorsFile::from_memory(const uint8_t* bytes, size_t size, std::string label) {
  auto impl = std::make_unique<Impl>();
  impl->label = std::move(label);
  impl->bytes = bytes;
  impl->size = size;
  impl->parse();
  return SafetensorsFile(std::move(impl));
}

SafetensorsFile::SafetensorsFile(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SafetensorsFile::SafetensorsFile(SafetensorsFile&&) noexcept = default;
SafetensorsFile& SafetensorsFile::operator=(SafetensorsFile&&) noexcept = default;
SafetensorsFile::~SafetensorsFile() = default;

const std::string& SafetensorsFile::path() const { return impl_->label; }

bool SafetensorsFile::has(const std::string& name) const { return impl_->index.count(name) != 0; }

const TensorView& SafetensorsFile::tensor(const std::string& name) const {
  auto it = impl_->index.find(name);
  if (it == impl_->index.end()) impl_->fail("no tensor named " + excerpt(name));
  return impl_->tensors[it->second];
}

const std::vector<TensorView>& SafetensorsFile::tensors() const { return impl_->tensors; }

const std::map<std::string, std::string>& SafetensorsFile::metadata() const { return impl_->metadata; }

std::vector<float> SafetensorsFile::to_f32(const std::string& name) const {
  const TensorView& t = tensor(name);
  std::vector<float> out(t.numel());
  copy_as_f32(t, out);
  return out;
}

std::vector<double> SafetensorsFile::to_f64(const std::string& name) const {
  const TensorView& t = tensor(name);
  std::vector<double> out(t.numel());
  for (size_t i = 0; i < out.size(); ++i) out[i] = element_as_f64(t, i);
  return out;
}

}  // namespace longstream::weights
