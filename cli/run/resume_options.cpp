#include "cli/run/resume_options.hpp"

namespace longstream::cli {
namespace {

io::ParsedArgs parse(const io::ArgParser& parser, std::vector<std::string> args) {
  std::vector<char*> ptrs;
  for (auto& a : args) ptrs.push_back(a.data());
  return parser.parse(int(ptrs.size()), ptrs.data());
}

std::string shown(const std::string& name, const std::string& value) {
  return value.empty() ? name : name + " " + value;
}

}  // namespace

std::optional<std::string> take_resume_folder(std::vector<std::string>& args, const std::string& usage) {
  for (size_t i = 0; i < args.size(); ++i) {
    std::string folder;
    if (args[i] == "--resume") {
      if (i + 1 >= args.size()) throw io::UsageError("--resume needs the output folder of the run to continue", usage);
      folder = args[i + 1];
      args.erase(args.begin() + long(i), args.begin() + long(i) + 2);
    } else if (args[i].rfind("--resume=", 0) == 0) {
      folder = args[i].substr(9);
      args.erase(args.begin() + long(i));
    } else {
      continue;
    }
    if (folder.empty()) throw io::UsageError("--resume needs the output folder of the run to continue", usage);
    return folder;
  }
  return std::nullopt;
}

std::vector<std::string> resumed_arguments(const io::ArgParser& parser, const std::vector<std::string>& saved,
                                           const std::vector<std::string>& given) {
  const io::ParsedArgs before = parse(parser, saved);
  std::vector<std::string> both = saved;
  both.insert(both.end(), given.begin(), given.end());
  const io::ParsedArgs now = parse(parser, both);
  std::vector<std::string> out = saved;
  for (const auto& [name, value] : now.values()) {
    if (name == "--quiet") {
      if (!before.has(name)) out.push_back(name);
      continue;
    }
    auto it = before.values().find(name);
    if (it == before.values().end())
      throw io::UsageError("--resume: the run was started without " + name +
                               " (a resumed run keeps the options it was started with)",
                           parser.usage());
    if (it->second != value)
      throw io::UsageError("--resume: " + shown(name, value) + " conflicts with the run's " + shown(name, it->second),
                           parser.usage());
  }
  return out;
}

}  // namespace longstream::cli
