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
  // Arguments that switch the command to another set of options (eval's --dataset): the
  // completion script offers the options of `<mode> --help` too.
  std::vector<std::string> option_modes;
  // Left out of `longstream --help`, the completion script and the man pages.
  bool hidden = false;
};

std::vector<Command>& commands();

struct CommandRegistration {
  CommandRegistration(std::string name, std::string summary, CommandFn run,
                      std::vector<std::string> option_modes = {}, bool hidden = false) {
    commands().push_back({std::move(name), std::move(summary), std::move(run), std::move(option_modes), hidden});
  }
};

}  // namespace longstream::cli
