#include "io/options/args.hpp"

#include <cstdlib>
#include <sstream>

namespace longstream::io {

bool ParsedArgs::has(const std::string& name) const { return values_.count(name) != 0; }

std::string ParsedArgs::get(const std::string& name, const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second;
}

long long ParsedArgs::get_int(const std::string& name, long long fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  long long v = std::strtoll(it->second.c_str(), &end, 10);
  if (it->second.empty() || *end != '\0')
    throw UsageError(name + " expects an integer, got '" + it->second + "'", usage_);
  return v;
}

double ParsedArgs::get_double(const std::string& name, double fallback) const {
  auto it = values_.find(name);
  if (it == values_.end()) return fallback;
  char* end = nullptr;
  double v = std::strtod(it->second.c_str(), &end);
  if (it->second.empty() || *end != '\0')
    throw UsageError(name + " expects a number, got '" + it->second + "'", usage_);
  return v;
}

ArgParser::ArgParser(std::string command, std::string summary)
    : command_(std::move(command)), summary_(std::move(summary)) {}

ArgParser& ArgParser::option(const std::string& name, const std::string& metavar,
                             const std::string& help, bool required,
                             const std::string& default_text) {
  specs_.push_back({name, metavar, help, default_text, "", true, required});
  return *this;
}

ArgParser& ArgParser::flag(const std::string& name, const std::string& help) {
  specs_.push_back({name, "", help, "", "", false, false});
  return *this;
}

ArgParser& ArgParser::retired(const std::string& name, const std::string& message) {
  specs_.push_back({name, "", "", "", message, false, false});
  return *this;
}

ArgParser& ArgParser::positional(const std::string& metavar, const std::string& help) {
  positionals_.emplace_back(metavar, help);
  return *this;
}

std::string ArgParser::usage() const {
  std::ostringstream out;
  out << "usage: " << command_;
  for (const auto& s : specs_) {
    if (!s.retired.empty()) continue;
    std::string item = s.takes_value ? s.name + " " + s.metavar : s.name;
    out << (s.required ? " " + item : " [" + item + "]");
  }
  for (const auto& p : positionals_) out << " " << p.first;
  return out.str();
}

std::string ArgParser::help() const {
  std::ostringstream out;
  out << usage() << "\n\n" << summary_ << "\n";
  if (!specs_.empty() || !positionals_.empty()) out << "\noptions:\n";
  for (const auto& p : positionals_) out << "  " << p.first << "\n      " << p.second << "\n";
  for (const auto& s : specs_) {
    if (!s.retired.empty()) continue;
    out << "  " << s.name << (s.takes_value ? " " + s.metavar : "") << "\n      " << s.help;
    if (!s.default_text.empty()) out << " (default: " << s.default_text << ")";
    if (s.required) out << " (required)";
    out << "\n";
  }
  out << "  --help\n      show this help\n";
  return out.str();
}

std::vector<OptionDecl> ArgParser::options() const {
  std::vector<OptionDecl> out;
  for (const auto& s : specs_)
    if (s.retired.empty()) out.push_back({s.name, s.takes_value ? s.metavar : ""});
  return out;
}

ParsedArgs ArgParser::parse(int argc, char** argv) const {
  ParsedArgs parsed;
  parsed.usage_ = usage();
  for (int i = 0; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") throw HelpRequested(help(), options());
    if (arg.rfind("--", 0) != 0) {
      if (parsed.positional_.size() >= positionals_.size())
        throw UsageError("unexpected argument '" + arg + "'", parsed.usage_);
      parsed.positional_.push_back(arg);
      continue;
    }
    std::string name = arg, value;
    bool inline_value = false;
    if (auto eq = arg.find('='); eq != std::string::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      inline_value = true;
    }
    const Spec* spec = nullptr;
    for (const auto& s : specs_)
      if (s.name == name) spec = &s;
    if (!spec) throw UsageError("unknown option '" + name + "'", parsed.usage_);
    if (!spec->retired.empty()) throw UsageError(spec->retired, parsed.usage_);
    if (spec->takes_value) {
      if (!inline_value) {
        if (i + 1 >= argc) throw UsageError(name + " needs a value " + spec->metavar, parsed.usage_);
        value = argv[++i];
      }
    } else if (inline_value) {
      throw UsageError(name + " takes no value", parsed.usage_);
    }
    parsed.values_[name] = value;
  }
  for (const auto& s : specs_)
    if (s.required && !parsed.has(s.name))
      throw UsageError("missing required option " + s.name, parsed.usage_);
  if (parsed.positional_.size() < positionals_.size())
    throw UsageError("missing " + positionals_[parsed.positional_.size()].first, parsed.usage_);
  return parsed;
}

}  // namespace longstream::io
