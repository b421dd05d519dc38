#include "engine/weights/weight_set.hpp"

#include <cstdio>
#include <unordered_set>

#include "engine/weights/int8_weights.hpp"

namespace longstream::weights {

namespace {

std::string shape_text(const std::vector<int64_t>& shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

std::string join(const std::vector<std::string>& items) {
  std::string s;
  for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s;
}

std::string with_commas(int64_t v) {
  std::string digits = std::to_string(v), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

// "3 missing (a, b, c)": built with append() (GCC 12 misfires -Wrestrict on
// "literal" + std::string&& chains).
std::string counted(const std::vector<std::string>& names, const char* what) {
  std::string s = std::to_string(names.size());
  s.append(" ").append(what).append(" (").append(join(names)).append(")");
  return s;
}

bool is_float_dtype(DType d) { return d == DType::F32 || d == DType::F16 || d == DType::BF16; }

}  // namespace

std::string canonical_weight_name(const std::string& stored_name) {
  static const std::string sampler = "sampler.";
  if (stored_name.rfind(sampler + kWeightPrefix, 0) == 0) return stored_name.substr(sampler.size());
  return stored_name;
}

std::string WeightSummary::line() const {
  std::string dtypes;
  for (const auto& [d, n] : tensors_by_dtype) {
    if (!dtypes.empty()) dtypes += "+";
    dtypes += dtype_name(d);
    if (tensors_by_dtype.size() > 1) dtypes.append("(").append(std::to_string(n)).append(")");
  }
  char size[32];
  if (bytes >= (1ull << 30)) std::snprintf(size, sizeof size, "%.2f GiB", bytes / double(1ull << 30));
  else std::snprintf(size, sizeof size, "%.1f MiB", bytes / double(1ull << 20));
  std::string out = with_commas(parameters);
  out.append(" parameters in ").append(std::to_string(tensors)).append(" tensors, ").append(dtypes).append(", ").append(size);
  return out;
}

WeightSet WeightSet::bind(const SafetensorsFile& file) { return bind(file, config_from_weights(file)); }

WeightSet WeightSet::bind(const SafetensorsFile& file, const ModelConfig& config) {
  WeightSet set;
  set.config_ = config;
  set.path_ = file.path();
  try {
    set.manifest_ = weight_manifest(config);
  } catch (const ConfigError& e) {
    throw WeightError(file.path() + ": " + e.what());
  }
  const int64_t expected_params = parameter_count(set.manifest_);
  if (config.num_parameters >= 0 && config.num_parameters != expected_params)
    throw WeightError(file.path() + ": config declares num_parameters " + std::to_string(config.num_parameters) +
                      " but its sizes give " + std::to_string(expected_params));

  // Stored names -> official names; both spellings of one key is ambiguous.
  std::unordered_map<std::string, const TensorView*> stored;
  for (const TensorView& t : file.tensors()) {
    std::string name = canonical_weight_name(t.name);
    if (!stored.emplace(name, &t).second)
      throw WeightError(file.path() + ": tensor '" + name + "' is stored twice (with and without the 'sampler.' prefix)");
  }

  std::vector<std::string> missing, misshaped, wrong_dtype, never_read;
  std::unordered_set<std::string> known;
  for (const WeightSpec& spec : set.manifest_) {
    known.insert(spec.name);
    auto it = stored.find(spec.name);
    if (it == stored.end()) {
      if (spec.used) missing.push_back(spec.name);
      continue;
    }
    const TensorView& t = *it->second;
    if (!spec.used) never_read.push_back(spec.name);
    if (t.shape != spec.shape) {
      if (spec.used) misshaped.push_back(spec.name + " " + shape_text(t.shape) + " (model " + shape_text(spec.shape) + ")");
      continue;
    }
    // An int8 weight (engine/weights/int8_weights.hpp): its codes, and its scales beside it.
    const TensorView* scales = nullptr;
    if (t.dtype == DType::I8 && stored_as_int8(spec)) {
      const std::string scale_name = int8_scale_name(spec.name);
      known.insert(scale_name);
      auto sit = stored.find(scale_name);
      if (sit == stored.end() || sit->second->dtype != DType::F32 ||
          sit->second->shape != std::vector<int64_t>{spec.shape[0]}) {
        if (spec.used) wrong_dtype.push_back(spec.name + " I8 without F32 scales " + scale_name + " [" +
                                             std::to_string(spec.shape[0]) + "]");
        continue;
      }
      scales = sit->second;
    } else if (!is_float_dtype(t.dtype)) {
      if (spec.used) wrong_dtype.push_back(spec.name + " " + dtype_name(t.dtype));
      continue;
    }
    set.bound_.emplace(spec.name, &t);
    if (scales) {
      set.int8_scales_.emplace(spec.name, scales);
      set.summary_.bytes += scales->nbytes;
    }
    set.summary_.tensors++;
    set.summary_.parameters += spec.numel();
    set.summary_.bytes += t.nbytes;
    set.summary_.tensors_by_dtype[t.dtype]++;
  }
  if (!missing.empty() || !misshaped.empty() || !wrong_dtype.empty()) {
    std::vector<std::string> parts;
    if (!missing.empty()) parts.push_back(counted(missing, "missing"));
    if (!misshaped.empty()) parts.push_back(counted(misshaped, "with the wrong shape"));
    if (!wrong_dtype.empty()) parts.push_back(counted(wrong_dtype, "not F32/F16/BF16"));
    std::string msg = file.path();
    msg.append(": weights do not match the model config: ");
    for (size_t i = 0; i < parts.size(); ++i) msg.append(i ? "; " : "").append(parts[i]);
    throw WeightError(msg);
  }

  std::vector<std::string> unknown;
  for (const TensorView& t : file.tensors())
    if (!known.count(canonical_weight_name(t.name))) unknown.push_back(t.name);
  std::vector<std::string> parts;
  if (!never_read.empty()) parts.push_back(counted(never_read, "tensors are never read by inference"));
  if (!unknown.empty()) parts.push_back(counted(unknown, "unknown tensors are ignored"));
  if (!parts.empty()) {
    set.warning_ = file.path();
    set.warning_.append(": warning: ");
    for (size_t i = 0; i < parts.size(); ++i) set.warning_.append(i ? "; " : "").append(parts[i]);
  }
  return set;
}

const TensorView& WeightSet::get(const std::string& name) const {
  auto it = bound_.find(name);
  if (it == bound_.end()) throw WeightError(path_ + ": no weight named '" + name + "' in the model");
  return *it->second;
}

const TensorView* WeightSet::int8_scales(const std::string& name) const {
  auto it = int8_scales_.find(name);
  return it == int8_scales_.end() ? nullptr : it->second;
}

std::vector<float> WeightSet::to_f32(const std::string& name) const {
  const TensorView& t = get(name);
  if (const TensorView* scales = int8_scales(name)) return dequantize_stored(t, *scales);
  std::vector<float> out(t.numel());
  copy_as_f32(t, out);
  return out;
}

}  // namespace longstream::weights
