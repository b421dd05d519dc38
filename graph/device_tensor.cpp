#include "graph/device_tensor.hpp"

#include <cstring>
#include <stdexcept>

#include "runtime/transfer.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::graph {

uint16_t float_to_half(float f) {
  uint32_t x;
  std::memcpy(&x, &f, 4);
  uint32_t sign = (x >> 16) & 0x8000u;
  uint32_t exp = (x >> 23) & 0xffu;
  uint32_t mant = x & 0x7fffffu;
  if (exp == 0xff) return static_cast<uint16_t>(sign | 0x7c00u | (mant ? 0x200u : 0));
  int e = static_cast<int>(exp) - 127 + 15;
  if (e >= 31) return static_cast<uint16_t>(sign | 0x7c00u);
  if (e <= 0) {
    if (e < -10) return static_cast<uint16_t>(sign);
    mant |= 0x800000u;
    uint32_t shift = static_cast<uint32_t>(14 - e);
    uint32_t half = mant >> shift;
    uint32_t rem = mant & ((1u << shift) - 1), mid = 1u << (shift - 1);
    if (rem > mid || (rem == mid && (half & 1))) ++half;
    return static_cast<uint16_t>(sign | half);
  }
  uint32_t half = (static_cast<uint32_t>(e) << 10) | (mant >> 13);
  uint32_t rem = mant & 0x1fffu;
  if (rem > 0x1000u || (rem == 0x1000u && (half & 1))) ++half;  // may carry into the exponent: correct
  return static_cast<uint16_t>(sign | half);
}

float half_to_float(uint16_t h) {
  uint32_t sign = (h & 0x8000u) << 16, exp = (h >> 10) & 0x1fu, mant = h & 0x3ffu, x;
  if (exp == 0) {
    if (mant == 0) x = sign;
    else {
      int e = -1;
      do { ++e; mant <<= 1; } while (!(mant & 0x400u));
      x = sign | (static_cast<uint32_t>(127 - 15 - e) << 23) | ((mant & 0x3ffu) << 13);
    }
  } else if (exp == 31) x = sign | 0x7f800000u | (mant << 13);
  else x = sign | ((exp - 15 + 127) << 23) | (mant << 13);
  float f;
  std::memcpy(&f, &x, 4);
  return f;
}

DeviceTensor::DeviceTensor(vk::Context& ctx, Shape shape, DType dtype, std::string name)
    : shape_(shape), dtype_(dtype), name_(std::move(name)) {
  // f16 tensors (weights, KV caches) are read and written by kernels with 16-bit storage.
  if (dtype_ == DType::F16 && !ctx.device().use_fp16())
    throw vk::DeviceUnsupported("f16 tensor " + name_ + ": " + ctx.device().fp16_unavailable() + "; use f32");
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
  std::vector<uint16_t> half(values.size());
  for (size_t i = 0; i < values.size(); ++i) half[i] = float_to_half(values[i]);
  vk::upload_bytes(ctx, slice(), 0, half.data(), bytes());
}

std::vector<float> DeviceTensor::download(vk::Context& ctx) const {
  std::vector<float> out(static_cast<size_t>(numel()));
  if (dtype_ == DType::F32) {
    vk::download_bytes(ctx, slice(), 0, out.data(), bytes());
  } else {
    std::vector<uint16_t> half(out.size());
    vk::download_bytes(ctx, slice(), 0, half.data(), bytes());
    for (size_t i = 0; i < out.size(); ++i) out[i] = half_to_float(half[i]);
  }
  return out;
}

void DeviceTensor::zero(vk::Context& ctx) { vk::zero_bytes(ctx, slice(), 0, bytes()); }

}  // namespace longstream::graph
