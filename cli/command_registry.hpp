#pragma once
// Subcommands register themselves with a static CommandRegistration in their own file,
// so adding a subcommand never edits main.cpp.
#include <functional>
#include <string>
#include <vector>

namespace longstream::cli {

// Runs a subcommand; argv[0] is the first argument after the subcommand name.
using CommandFn = std::function<int(int argc, char** argv)>;

struct Command {
  std::string name;
  std::string summary;
  CommandFn run;
};

std::vector<Command>& commands();

struct CommandRegistration {
  CommandRegistration(std::string name, std::string summary, CommandFn run) {
    commands().push_back({std::move(name), std::move(summary), std::move(run)});
  }
};

}  // namespace longstream::cli
