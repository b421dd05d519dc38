#include "engine/model/builtin_configs.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/weights/builtin_configs.hpp"

namespace longstream::model {

weights::ModelConfig builtin_config(const std::string& name) {
  if (name == "released") return weights::ModelConfig::released();
  if (name == "tiny") return weights::tiny_config();
  std::ifstream in(name);
  if (!in) throw std::invalid_argument("model config '" + name + "' is neither 'released', 'tiny' nor a readable JSON file");
  std::stringstream text;
  text << in.rdbuf();
  return weights::ModelConfig::parse(text.str());
}

}  // namespace longstream::model
