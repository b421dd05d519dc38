#include "engine/weights/int8_weights.hpp"

#include <cstring>
#include <memory>

#include "numeric/int8_rows.hpp"

namespace longstream::weights {

std::string int8_scale_name(const std::string& weight_name) { return weight_name + "_scale"; }

bool stored_as_int8(const WeightSpec& spec) { return spec.int8 && spec.kind != WeightKind::ConvTranspose; }

void add_int8_weight(SafetensorsWriter& writer, const WeightSpec& spec,
                     const std::function<void(std::vector<float>&)>& read) {
  const int64_t rows = spec.shape.at(0);
  std::vector<float> values;
  read(values);
  const std::vector<float> scales = numeric::quantize_rows(values, rows).scales;
  writer.add_deferred(spec.name, DType::I8, spec.shape, [read, rows](uint8_t* dst, size_t nbytes) {
    std::vector<float> v;
    read(v);
    const numeric::Int8Rows q = numeric::quantize_rows(v, rows);
    if (nbytes != q.codes.size()) throw SafetensorsError("int8 weight: buffer size mismatch");
    std::memcpy(dst, q.codes.data(), nbytes);
  });
  writer.add(int8_scale_name(spec.name), DType::F32, {rows}, scales.data(), scales.size() * sizeof(float));
}

std::vector<float> dequantize_stored(const TensorView& codes, const TensorView& scales) {
  if (codes.dtype != DType::I8 || scales.dtype != DType::F32 || codes.shape.empty() ||
      scales.shape != std::vector<int64_t>{codes.shape[0]})
    throw SafetensorsError(codes.name + ": an int8 weight needs I8 codes and F32 scales [" +
                           (codes.shape.empty() ? std::string("?") : std::to_string(codes.shape[0])) + "] in " +
                           scales.name);
  numeric::Int8Rows q{std::vector<int8_t>(codes.numel()), std::vector<float>(scales.numel())};
  std::memcpy(q.codes.data(), codes.data, q.codes.size());
  copy_as_f32(scales, q.scales);
  return numeric::dequantize_rows(q);
}

}  // namespace longstream::weights
