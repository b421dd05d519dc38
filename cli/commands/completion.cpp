// longstream completion bash: the bash completion script, generated from every command's
// option declarations (io/options/bash_completion.*), so it completes what the parsers
// accept. longstream completion commands: each command and its summary, a tab between,
// for the man pages (cmake/ManPages.cmake). Hidden: the build runs it, users need not.
#include <algorithm>
#include <iostream>

#include "cli/command_registry.hpp"
#include "io/options/args.hpp"
#include "io/options/bash_completion.hpp"

namespace longstream::cli {
namespace {

std::vector<Command> visible_commands() {
  std::vector<Command> out;
  for (const auto& c : commands())
    if (!c.hidden) out.push_back(c);
  std::sort(out.begin(), out.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  return out;
}

io::CompletedCommand completed(const Command& command) {
  io::CompletedCommand out{command.name, io::declared_options(command.run)};
  for (const auto& mode : command.option_modes)
    for (const auto& option : io::declared_options(command.run, {mode}))
      if (std::none_of(out.options.begin(), out.options.end(), [&](const io::OptionDecl& o) { return o.name == option.name; }))
        out.options.push_back(option);
  return out;
}

int run_completion(int argc, char** argv) {
  io::ArgParser parser("longstream completion", "Print the bash completion script (bash) or the commands (commands).");
  parser.positional("bash|commands", "what to print");
  const io::ParsedArgs args = parser.parse(argc, argv);
  const std::string what = args.positional().front();
  if (what == "commands") {
    for (const auto& c : visible_commands()) std::cout << c.name << "\t" << c.summary << "\n";
    return 0;
  }
  if (what != "bash") throw io::UsageError("unknown completion '" + what + "' (bash or commands)", parser.usage());
  std::vector<io::CompletedCommand> completions;
  for (const auto& c : visible_commands()) completions.push_back(completed(c));
  std::cout << io::bash_completion("longstream", completions, {"--help", "--version"});
  return 0;
}

const CommandRegistration registration("completion", "print the bash completion script", run_completion, {},
                                       /*hidden=*/true);

}  // namespace
}  // namespace longstream::cli
