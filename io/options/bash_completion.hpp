#pragma once
// Bash completion scripts generated from the option declarations (ArgParser), so that the
// script completes exactly the options the parsers accept and never goes stale. The build
// writes them with `longstream completion bash` and `longstream-bench --completion bash`
// (cmake/Packaging.cmake installs them).
#include <functional>
#include <string>
#include <vector>

#include "io/options/args.hpp"

namespace longstream::io {

// The options a command declares: runs `parse` on `mode_arguments` followed by --help and
// returns what its HelpRequested lists. `parse` gets argc/argv as ArgParser::parse does.
std::vector<OptionDecl> declared_options(const std::function<int(int, char**)>& parse,
                                         const std::vector<std::string>& mode_arguments = {});

// A command of a program with subcommands, with the options it declares.
struct CompletedCommand {
  std::string name;
  std::vector<OptionDecl> options;
};

// The script for a program with subcommands: the first word completes to a command or one
// of `top_level_words` (--help, --version), later ones to that command's options and their values.
std::string bash_completion(const std::string& program, const std::vector<CompletedCommand>& commands,
                            const std::vector<std::string>& top_level_words);
// The script for a program without subcommands (longstream-bench).
std::string bash_completion(const std::string& program, const std::vector<OptionDecl>& options);

}  // namespace longstream::io
