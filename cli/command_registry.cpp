#include "cli/command_registry.hpp"

namespace longstream::cli {

std::vector<Command>& commands() {
  static std::vector<Command> registry;
  return registry;
}

}  // namespace longstream::cli
