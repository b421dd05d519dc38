#pragma once
// Small declarative option parser shared by every subcommand.
//
//   ArgParser p("longstream convert", "Convert a PyTorch checkpoint to safetensors");
//   p.option("--checkpoint", "FILE", "official .pt checkpoint", /*required=*/true);
//   p.flag("--force", "replace an existing output");
//   ParsedArgs a = p.parse(argc, argv);   // throws UsageError / HelpRequested
//   a.get("--checkpoint"); a.has("--force"); a.get_int("--window", 48);
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace longstream::io {

// Bad command line: message plus the subcommand's usage line. Exit code 2.
class UsageError : public std::runtime_error {
 public:
  UsageError(const std::string& message, std::string usage)
      : std::runtime_error(message), usage_(std::move(usage)) {}
  const std::string& usage() const { return usage_; }

 private:
  std::string usage_;
};

// One option as the help lists it: its name and its value's metavar ("" for a flag). What
// shell completion and man pages are generated from (bash_completion.hpp).
struct OptionDecl {
  std::string name, metavar;
};

// --help was given; what() is the full text to print, options() the options it lists
// (empty where the help text is written by hand). Exit code 0.
class HelpRequested : public std::runtime_error {
 public:
  explicit HelpRequested(const std::string& help, std::vector<OptionDecl> options = {})
      : std::runtime_error(help), options_(std::move(options)) {}
  const std::vector<OptionDecl>& options() const { return options_; }

 private:
  std::vector<OptionDecl> options_;
};

class ParsedArgs {
 public:
  bool has(const std::string& name) const;
  std::string get(const std::string& name, const std::string& fallback = "") const;
  long long get_int(const std::string& name, long long fallback) const;
  double get_double(const std::string& name, double fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }
  // Every option given, with its value ("" for flags).
  const std::map<std::string, std::string>& values() const { return values_; }
  // The command's usage line, for usage errors raised after parsing.
  const std::string& usage() const { return usage_; }

 private:
  friend class ArgParser;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
  std::string usage_;
};

class ArgParser {
 public:
  ArgParser(std::string command, std::string summary);
  ArgParser& option(const std::string& name, const std::string& metavar,
                    const std::string& help, bool required = false,
                    const std::string& default_text = "");
  ArgParser& flag(const std::string& name, const std::string& help);
  ArgParser& positional(const std::string& metavar, const std::string& help);
  // An option that no longer exists: giving it is a usage error saying `message` (what
  // to use instead). Not listed in usage or help.
  ArgParser& retired(const std::string& name, const std::string& message);
  // argv[0] must be the first argument after the subcommand name's own position
  // (i.e. pass argc/argv starting at the first option).
  ParsedArgs parse(int argc, char** argv) const;
  std::string usage() const;
  std::string help() const;
  // The options help() lists (not the retired ones), in declaration order.
  std::vector<OptionDecl> options() const;

 private:
  struct Spec {
    std::string name, metavar, help, default_text;
    std::string retired;  // non-empty: the option is gone, this says what replaces it
    bool takes_value = true;
    bool required = false;
  };
  std::string command_, summary_;
  std::vector<Spec> specs_;
  std::vector<std::pair<std::string, std::string>> positionals_;
};

}  // namespace longstream::io
