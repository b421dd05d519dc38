#include "engine/weights/config_object.hpp"

#include <cmath>
#include <limits>

namespace longstream::weights {

namespace {

std::string shown(const ConfigJson& v) {
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

}  // namespace

void config_fail(const std::string& problem) { throw ConfigError("config: " + problem); }

const ConfigJson& ConfigObject::need(const char* key) const {
  auto it = obj_.find(key);
  if (it == obj_.end()) config_fail(std::string("missing required field '") + key + "'");
  return *it;
}

int64_t ConfigObject::integer(const char* key, const ConfigJson& v, int64_t min) const {
  int64_t out = 0;
  if (v.is_number_integer()) {
    out = v.get<int64_t>();
  } else if (v.is_number_float() && std::isfinite(v.get<double>()) && v.get<double>() == std::floor(v.get<double>()) &&
             std::fabs(v.get<double>()) < 9e15) {
    out = static_cast<int64_t>(v.get<double>());
  } else {
    config_fail(std::string("field '") + key + "' must be an integer, got " + shown(v));
  }
  if (out < min)
    config_fail(std::string("field '") + key + "' must be " + (min > 0 ? "positive" : "non-negative") + ", got " + shown(v));
  return out;
}

int ConfigObject::int_at_least(const char* key, int64_t min) const {
  int64_t v = integer(key, need(key), min);
  if (v > std::numeric_limits<int>::max()) config_fail(std::string("field '") + key + "' is too large: " + std::to_string(v));
  return static_cast<int>(v);
}

double ConfigObject::number(const char* key, bool must_be_positive) const {
  const ConfigJson& v = need(key);
  if (!v.is_number() || !std::isfinite(v.get<double>()))
    config_fail(std::string("field '") + key + "' must be a finite number, got " + shown(v));
  double d = v.get<double>();
  if (must_be_positive && !(d > 0)) config_fail(std::string("field '") + key + "' must be positive, got " + shown(v));
  return d;
}

bool ConfigObject::boolean(const char* key) const {
  const ConfigJson& v = need(key);
  if (!v.is_boolean()) config_fail(std::string("field '") + key + "' must be true or false, got " + shown(v));
  return v.get<bool>();
}

std::string ConfigObject::string(const char* key) const {
  const ConfigJson& v = need(key);
  if (!v.is_string()) config_fail(std::string("field '") + key + "' must be a string, got " + shown(v));
  return v.get<std::string>();
}

std::vector<int> ConfigObject::int_list(const char* key, size_t min_size, int64_t min_value) const {
  const ConfigJson& v = need(key);
  if (!v.is_array() || v.size() < min_size)
    config_fail(std::string("field '") + key + "' must be a list of at least " + std::to_string(min_size) +
                " integers, got " + shown(v));
  std::vector<int> out;
  for (const auto& e : v) {
    int64_t x = integer(key, e, min_value);
    if (x > std::numeric_limits<int>::max()) config_fail(std::string("field '") + key + "' has a too large entry");
    out.push_back(static_cast<int>(x));
  }
  return out;
}

std::vector<std::string> ConfigObject::string_list(const char* key) const {
  const ConfigJson& v = need(key);
  if (!v.is_array()) config_fail(std::string("field '") + key + "' must be a list of strings, got " + shown(v));
  std::vector<std::string> out;
  for (const auto& e : v) {
    if (!e.is_string()) config_fail(std::string("field '") + key + "' must be a list of strings, got " + shown(v));
    out.push_back(e.get<std::string>());
  }
  return out;
}

std::array<double, 3> ConfigObject::triple(const ConfigJson& parent, const char* key, const char* label) const {
  auto it = parent.find(key);
  if (it == parent.end() || !it->is_array() || it->size() != 3)
    config_fail(std::string("field '") + label + "' must be a list of 3 numbers");
  std::array<double, 3> out{};
  for (size_t i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) config_fail(std::string("field '") + label + "' must be a list of 3 numbers");
    out[i] = (*it)[i].get<double>();
  }
  return out;
}

DptOutput ConfigObject::dpt_output(const char* key) const {
  const ConfigJson& v = need(key);
  if (!v.is_object()) config_fail(std::string("field '") + key + "' must be an object");
  ConfigObject sub(v);
  DptOutput out;
  try {
    out.output_dim = sub.positive("output_dim");
    out.activation = sub.string("activation");
    out.conf_activation = sub.string("conf_activation");
  } catch (const ConfigError& e) {
    // Re-label the nested field ("config: field 'output_dim'" -> "point_head.output_dim").
    std::string msg = e.what();
    for (const char* inner : {"output_dim", "activation", "conf_activation"}) {
      std::string from = std::string("'") + inner + "'";
      if (auto pos = msg.find(from); pos != std::string::npos) {
        msg.replace(pos, from.size(), std::string("'") + key + "." + inner + "'");
        break;
      }
    }
    throw ConfigError(msg);
  }
  return out;
}

ImageNormalization ConfigObject::normalization(const char* key) const {
  const ConfigJson& norm = need(key);
  if (!norm.is_object()) config_fail(std::string("field '") + key + "' must be an object with mean and std");
  const std::string k = key;
  return {triple(norm, "mean", (k + ".mean").c_str()), triple(norm, "std", (k + ".std").c_str())};
}

}  // namespace longstream::weights
