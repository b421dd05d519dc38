#include "graph/device_tensor.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "numeric/float16.hpp"
#include "numeric/int8_rows.hpp"
#include "runtime/transfer.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::graph {

DeviceTensor::DeviceTensor(vk::Context& ctx, Shape shape, DType dtype, std::string name, Int8Layout int8)
    : shape_(shape), dtype_(dtype), int8_(int8), name_(std::move(name)) {
  // f16 tensors (weights, KV caches) are read and written by kernels with 16-bit storage.
  if (dtype_ == DType::F16 && !ctx.device().use_fp16())
    throw vk::DeviceUnsupported("f16 tensor " + name_ + ": " + ctx.device().fp16_unavailable() + "; use f32");
  if (dtype_ == DType::I8) ctx.device().require_int8("int8 tensor " + name_, "f16 or f32");
  allocation_ = ctx.device_memory().allocate(bytes());
}

void DeviceTensor::upload(vk::Context& ctx, std::span<const float> values) {
  if (static_cast<int64_t>(values.size()) != numel())
    throw std::invalid_argument("upload to " + name_ + " " + shape_.str() + ": got " + std::to_string(values.size()) +
                                " values");
  if (dtype_ == DType::F32) {
    vk::upload_bytes(ctx, slice(), 0, values.data(), bytes());
    return;
  }
  if (dtype_ == DType::I8) {
    if (is_int8_matrix()) {
      const numeric::Int8Rows q = numeric::quantize_rows(values, shape_[0]);
      upload_int8(ctx, q.codes, q.scales);
      return;
    }
    std::vector<int8_t> codes(values.size());
    for (size_t i = 0; i < values.size(); ++i)
      codes[i] = static_cast<int8_t>(std::clamp(std::nearbyint(values[i]), -127.0f, 127.0f));
    vk::upload_bytes(ctx, slice(), 0, codes.data(), bytes());
    return;
  }
  std::vector<uint16_t> half(values.size());
  for (size_t i = 0; i < values.size(); ++i) half[i] = numeric::float_to_half(values[i]);
  vk::upload_bytes(ctx, slice(), 0, half.data(), bytes());
}

std::vector<float> DeviceTensor::download(vk::Context& ctx) const {
  std::vector<float> out(static_cast<size_t>(numel()));
  if (dtype_ == DType::F32) {
    vk::download_bytes(ctx, slice(), 0, out.data(), bytes());
  } else if (dtype_ == DType::I8) {
    if (is_int8_matrix()) {
      numeric::Int8Rows q{std::vector<int8_t>(out.size()), std::vector<float>(static_cast<size_t>(shape_[0]))};
      vk::download_bytes(ctx, slice(), 0, q.codes.data(), q.codes.size());
      vk::download_bytes(ctx, slice(), int8_scales_offset(numel()), q.scales.data(), q.scales.size() * sizeof(float));
      out = numeric::dequantize_rows(q);
    } else {
      std::vector<int8_t> codes(out.size());
      vk::download_bytes(ctx, slice(), 0, codes.data(), bytes());
      std::copy(codes.begin(), codes.end(), out.begin());
    }
  } else {
    std::vector<uint16_t> half(out.size());
    vk::download_bytes(ctx, slice(), 0, half.data(), bytes());
    for (size_t i = 0; i < out.size(); ++i) out[i] = numeric::half_to_float(half[i]);
  }
  return out;
}

void DeviceTensor::upload_int8(vk::Context& ctx, std::span<const int8_t> codes, std::span<const float> scales) {
  if (!is_int8_matrix() || static_cast<int64_t>(codes.size()) != numel() ||
      static_cast<int64_t>(scales.size()) != shape_[0])
    throw std::invalid_argument("int8 upload to " + name_ + " " + shape_.str() + ": got " + std::to_string(codes.size()) +
                                " codes and " + std::to_string(scales.size()) + " scales");
  vk::upload_bytes(ctx, slice(), 0, codes.data(), codes.size());
  vk::upload_bytes(ctx, slice(), int8_scales_offset(numel()), scales.data(), scales.size() * sizeof(float));
}

void DeviceTensor::zero(vk::Context& ctx) { vk::zero_bytes(ctx, slice(), 0, bytes()); }

}  // namespace longstream::graph
