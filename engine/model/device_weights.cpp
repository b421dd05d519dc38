#include "engine/model/device_weights.hpp"

#include <cstdio>
#include <stdexcept>

#include "engine/weights/random_weights.hpp"
#include "engine/weights/weight_set.hpp"
#include "graph/ops/conv.hpp"
#include "numeric/int8_rows.hpp"

namespace longstream::model {
namespace {

std::string short_name(const std::string& name) {
  const std::string prefix = weights::kWeightPrefix;
  return name.rfind(prefix, 0) == 0 ? name.substr(prefix.size()) : name;
}

// Tokens and tables the host needs for per-resolution tables or token assembly.
bool keep_on_host(const std::string& n) {
  for (const char* k : {"pos_embed", "cls_token", "register_tokens", "camera_token_norm", "register_token_norm",
                        "scale_token", "empty_pose_tokens"})
    if (n.find(k) != std::string::npos) return true;
  return false;
}

}  // namespace

std::string WeightLoadSummary::line(const std::string& device_name) const {
  char buf[256];
  std::snprintf(buf, sizeof buf, "weights: %lld parameters in %zu tensors, %s, %.2f GiB on %s",
                static_cast<long long>(parameters), tensors, dtype.c_str(), double(device_bytes) / (1ull << 30),
                device_name.c_str());
  return buf;
}

DeviceWeights::DeviceWeights(vk::Context& ctx, const weights::WeightSet& set, graph::DType dtype) : config_(set.config()) {
  load(ctx, set.manifest(), [&](const weights::WeightSpec& w, std::vector<float>& out) { out = set.to_f32(w.name); }, dtype,
       [&](const weights::WeightSpec& w) {
         const weights::TensorView* scales = set.int8_scales(w.name);
         std::vector<float> out;
         if (scales) {
           out.resize(scales->numel());
           weights::copy_as_f32(*scales, out);
         }
         return out;
       });
}

DeviceWeights::DeviceWeights(vk::Context& ctx, const weights::ModelConfig& config, graph::DType dtype, uint64_t seed)
    : config_(config) {
  weights::RandomWeights random(config, seed);
  load(ctx, random.manifest(),
       [&](const weights::WeightSpec& w, std::vector<float>& out) {
         out.resize(static_cast<size_t>(w.numel()));
         random.fill(w, out);
       },
       dtype);
}

void DeviceWeights::load(vk::Context& ctx, const std::vector<weights::WeightSpec>& manifest,
                         const std::function<void(const weights::WeightSpec&, std::vector<float>&)>& source,
                         graph::DType dtype, const StoredScales& stored_scales) {
  using weights::WeightKind;
  std::vector<float> values;
  for (const auto& w : manifest) {
    if (!w.used) continue;
    source(w, values);
    const std::string name = short_name(w.name);
    graph::Shape shape;
    graph::DType t = graph::DType::F32;
    const auto& s = w.shape;
    // int8 quantises the matrices the manifest marks; the others stay f32 (WeightSpec::int8).
    const graph::DType matrix_dtype = dtype != graph::DType::I8 ? dtype : w.int8 ? dtype : graph::DType::F32;
    switch (w.kind) {
      case WeightKind::Linear:
        shape = graph::Shape{s[0], s[1]};
        t = matrix_dtype;
        break;
      case WeightKind::Conv:
        values = graph::ops::reorder_conv_weight(values, s[0], s[1], s[2], s[3]);
        shape = graph::Shape{s[0], s[2], s[3], s[1]};
        t = matrix_dtype;
        break;
      case WeightKind::ConvTranspose:
        if (s[2] != s[3]) throw std::invalid_argument(w.name + ": transposed conv kernel must be square");
        values = graph::ops::reorder_conv_transpose_weight(values, s[0], s[1], s[2]);
        shape = graph::Shape{s[2] * s[3] * s[1], s[0]};
        t = matrix_dtype;
        break;
      default:
        shape = graph::Shape{static_cast<int64_t>(values.size())};
        break;
    }
    auto tensor = std::make_unique<graph::DeviceTensor>(ctx, shape, t, name);
    std::vector<float> scales = t == graph::DType::I8 && stored_scales ? stored_scales(w) : std::vector<float>{};
    if (!scales.empty()) {  // stored int8: the file's codes and scales, exactly
      const numeric::Int8Rows q = numeric::quantize_rows_with(values, std::move(scales));
      tensor->upload_int8(ctx, q.codes, q.scales);
    } else {
      tensor->upload(ctx, values);
    }
    summary_.device_bytes += tensor->bytes();
    summary_.parameters += static_cast<int64_t>(values.size());
    summary_.tensors++;
    if (keep_on_host(name)) host_[name] = values;
    tensors_[name] = std::move(tensor);
  }
  summary_.dtype = dtype == graph::DType::F16  ? "f16 matrices, f32 vectors"
                   : dtype == graph::DType::I8 ? "int8 matrices (f32 row scales), f32 vectors, embeddings, last layers"
                                               : "f32";
}

const graph::DeviceTensor& DeviceWeights::get(const std::string& name) const {
  auto it = tensors_.find(name);
  if (it == tensors_.end()) throw std::out_of_range("weight '" + name + "' is not loaded");
  return *it->second;
}

const std::vector<float>& DeviceWeights::host(const std::string& name) const {
  auto it = host_.find(name);
  if (it == host_.end()) throw std::out_of_range("no host copy of weight '" + name + "'");
  return it->second;
}

}  // namespace longstream::model
