#pragma once
// Int8 weights in a weight file (`convert --weights-dtype int8`): each matrix the manifest
// marks (WeightSpec::int8) whose output channel is its leading axis (linear [out, in],
// conv [out, in, kh, kw]) is stored as I8 codes of its official shape plus an F32 tensor
// of per-output-channel scales [out] named int8_scale_name(key), quantised as the device
// does (numeric/int8_rows.hpp). Transposed convs ([in, out, s, s]) stay in the float
// dtype: the device quantises their GEMM rows (s*s*out) itself. Loading such a file with
// --weights-dtype int8 gives the device the stored codes again (quantising codes * scale
// is the identity on the codes); any other dtype reads codes * scale.
#include <functional>
#include <string>
#include <vector>

#include "engine/weights/safetensors.hpp"
#include "engine/weights/weight_manifest.hpp"

namespace longstream::weights {

std::string int8_scale_name(const std::string& weight_name);  // "X.weight" -> "X.weight_scale"
// Whether a file written with int8 weights stores this tensor as codes and scales.
bool stored_as_int8(const WeightSpec& spec);
// Adds spec's codes (deferred) and scales to `writer`; `read` fills the f32 values of the
// official layout (called twice: once now for the scales, once while writing the codes).
void add_int8_weight(SafetensorsWriter& writer, const WeightSpec& spec,
                     const std::function<void(std::vector<float>&)>& read);
// codes * row scales of a stored int8 weight.
std::vector<float> dequantize_stored(const TensorView& codes, const TensorView& scales);

}  // namespace longstream::weights
