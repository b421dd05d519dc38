// Fuzzes the model configuration parser (the `config` JSON of a weight file's
// metadata) through its public interface only: ModelConfig::parse must accept the
// text or throw ConfigError, and anything it accepts must survive the documented
// round trip parse(to_json()) == value.
#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/weights/model_config.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {

bool model_config(const uint8_t* data, size_t size) {
  using longstream::weights::ConfigError;
  using longstream::weights::ModelConfig;
  ModelConfig config;
  try {
    config = ModelConfig::parse(std::string(reinterpret_cast<const char*>(data), size));
  } catch (const ConfigError&) {
    return false;
  }
  const std::string json = config.to_json();
  try {
    if (!(ModelConfig::parse(json) == config)) throw InvariantError("parse(to_json()) differs from the parsed config");
  } catch (const ConfigError& e) {
    throw InvariantError(std::string("to_json() of an accepted config does not parse: ") + e.what());
  }
  try {
    config.check_supported();
  } catch (const ConfigError&) {
  }
  return true;
}

}  // namespace longstream::fuzz
