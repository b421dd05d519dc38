#pragma once
// Typed, validating access to the members of a config JSON object. Every failure is a
// one-line ConfigError naming the field ("config: field 'depth' must be positive, got -3").
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/weights/model_config.hpp"

namespace longstream::weights {

using ConfigJson = nlohmann::ordered_json;

// Throws ConfigError("config: " + problem).
[[noreturn]] void config_fail(const std::string& problem);

class ConfigObject {
 public:
  explicit ConfigObject(const ConfigJson& obj) : obj_(obj) {}

  const ConfigJson& need(const char* key) const;
  bool present(const char* key) const { return obj_.contains(key); }

  // `v` is the value of `key` (or an entry of its list); integral floats are accepted.
  int64_t integer(const char* key, const ConfigJson& v, int64_t min) const;
  int int_at_least(const char* key, int64_t min) const;
  int positive(const char* key) const { return int_at_least(key, 1); }
  int non_negative(const char* key) const { return int_at_least(key, 0); }

  double number(const char* key, bool must_be_positive) const;
  double positive_number(const char* key) const { return number(key, true); }
  double any_number(const char* key) const { return number(key, false); }

  bool boolean(const char* key) const;
  std::string string(const char* key) const;
  std::string optional_string(const char* key) const { return present(key) ? string(key) : std::string(); }

  std::vector<int> int_list(const char* key, size_t min_size, int64_t min_value) const;
  std::vector<std::string> string_list(const char* key) const;
  // parent[key] as 3 numbers; errors name `label` (the dotted path).
  std::array<double, 3> triple(const ConfigJson& parent, const char* key, const char* label) const;

  DptOutput dpt_output(const char* key) const;
  ImageNormalization normalization(const char* key) const;

 private:
  const ConfigJson& obj_;
};

}  // namespace longstream::weights
