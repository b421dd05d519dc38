#include "engine/convert/convert_checkpoint.hpp"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "engine/convert/torch_checkpoint.hpp"
#include "engine/weights/int8_weights.hpp"
#include "engine/version.hpp"
#include "engine/weights/model_config.hpp"
#include "engine/weights/weight_manifest.hpp"

namespace longstream::convert {

namespace {

using weights::DType;

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string join(const std::vector<std::string>& items, size_t limit) {
  std::string s;
  for (size_t i = 0; i < items.size() && i < limit; ++i) s += (i ? ", " : "") + items[i];
  if (items.size() > limit) s += ", ... (" + std::to_string(items.size() - limit) + " more)";
  return s;
}

// " 2 missing (a, b);" -- every name, so the user sees the whole problem at once.
std::string counted(const std::vector<std::string>& names, const char* what) {
  std::string s(" ");
  s.append(std::to_string(names.size())).append(" ").append(what).append(" (");
  s.append(join(names, SIZE_MAX)).append(");");
  return s;
}

// The config JSON to embed: the released one, or the user's file once it parses.
std::string config_json(const std::string& path, weights::ModelConfig& config) {
  if (path.empty()) {
    config = weights::ModelConfig::released();
    return config.to_json();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw weights::ConfigError(path + ": cannot read the config file");
  std::stringstream text;
  text << in.rdbuf();
  try {
    config = weights::ModelConfig::parse(text.str());
  } catch (const weights::ConfigError& e) {
    throw weights::ConfigError(path + ": " + e.what());
  }
  // Keep the user's fields (also the documentary ones) but store it compactly.
  return nlohmann::ordered_json::parse(text.str()).dump();
}

}  // namespace

std::string ConvertReport::text() const {
  std::ostringstream out;
  out << "state dict: " << state_dict_source << (stripped_sampler_prefix ? " (stripped the 'sampler.' prefix)" : "") << "\n";
  out << "tensors written: " << tensors_written << " (" << parameters << " parameters, " << bytes << " bytes)\n";
  out << "keys ignored: " << ignored.size() << (ignored.empty() ? "" : " (" + join(ignored, 20) + ")") << "\n";
  out << "keys missing: " << missing.size() << (missing.empty() ? "" : " (" + join(missing, 20) + "; never read by inference)") << "\n";
  return out.str();
}

ConvertReport convert_checkpoint(const ConvertOptions& options) {
  if (options.dtype != DType::F32 && options.dtype != DType::F16 && options.dtype != DType::I8)
    throw CheckpointError("convert: output dtype must be F32, F16 or I8");
  namespace fs = std::filesystem;
  std::error_code ec;
  // Fail before the (long) read when the output could not be written anyway.
  if (!options.overwrite && fs::exists(options.output, ec))
    throw weights::SafetensorsError(options.output + ": refusing to overwrite an existing file (use --force)");

  weights::ModelConfig config;
  const std::string config_text = config_json(options.config_path, config);
  const std::vector<weights::WeightSpec> manifest = weights::weight_manifest(config);
  if (config.num_parameters >= 0 && config.num_parameters != weights::parameter_count(manifest))
    throw weights::ConfigError("config declares num_parameters " + std::to_string(config.num_parameters) +
                               " but its sizes give " + std::to_string(weights::parameter_count(manifest)));
  std::unordered_map<std::string, const weights::WeightSpec*> by_name;
  for (const auto& w : manifest) by_name.emplace(w.name, &w);

  TorchCheckpoint ckpt = TorchCheckpoint::open(options.checkpoint);
  StateDict sd = select_state_dict(ckpt);

  ConvertReport report;
  report.state_dict_source = sd.source;
  report.stripped_sampler_prefix = sd.stripped_sampler_prefix;
  report.ignored = sd.non_tensor_keys;

  weights::SafetensorsWriter writer;
  std::vector<std::string> misshaped;
  std::unordered_set<std::string> seen;
  for (const auto& [name, tensor] : sd.tensors) {
    auto it = by_name.find(name);
    if (it == by_name.end()) {
      report.ignored.push_back(name);
      continue;
    }
    const weights::WeightSpec& spec = *it->second;
    if (tensor->shape != spec.shape) {
      misshaped.push_back(name + " " + shape_text(tensor->shape) + " (model " + shape_text(spec.shape) + ")");
      seen.insert(name);
      continue;
    }
    if (!tensor->storage->dtype || (*tensor->storage->dtype != DType::F32 && *tensor->storage->dtype != DType::F16 &&
                                    *tensor->storage->dtype != DType::BF16 && *tensor->storage->dtype != DType::F64))
      throw CheckpointError(options.checkpoint + ": tensor '" + name + "' has storage type " +
                            tensor->storage->type_name + ", not a floating-point type");
    seen.insert(name);
    const TensorRef* t = tensor;
    if (options.dtype == DType::I8 && weights::stored_as_int8(spec)) {
      weights::add_int8_weight(writer, spec, [&ckpt, t, &spec](std::vector<float>& v) {
        v.resize(static_cast<size_t>(spec.numel()));
        ckpt.copy_tensor(*t, DType::F32, reinterpret_cast<uint8_t*>(v.data()));
      });
    } else {  // int8 files keep the vectors (and what int8 does not quantise) in f32
      const DType out = options.dtype == DType::I8 ? DType::F32 : options.dtype;
      writer.add_deferred(name, out, tensor->shape,
                          [&ckpt, t, out](uint8_t* dst, size_t) { ckpt.copy_tensor(*t, out, dst); });
    }
    report.tensors_written++;
    report.parameters += spec.numel();
  }
  std::vector<std::string> missing_needed;
  for (const auto& w : manifest) {
    if (seen.count(w.name)) continue;
    (w.used ? missing_needed : report.missing).push_back(w.name);
  }
  if (!missing_needed.empty() || !misshaped.empty()) {
    std::string msg = options.checkpoint + ": checkpoint does not match the model config:";
    if (!missing_needed.empty()) msg += counted(missing_needed, "missing");
    if (!misshaped.empty()) msg += counted(misshaped, "with the wrong shape");
    msg.pop_back();
    throw CheckpointError(msg);
  }

  writer.set_metadata("config", config_text);
  writer.set_metadata("generator", std::string("longstream convert ") + version());
  writer.set_metadata("source_checkpoint", fs::path(options.checkpoint).filename().string());
  report.bytes = writer.data_bytes();
  writer.write(options.output, options.overwrite);
  return report;
}

}  // namespace longstream::convert
