#include "io/options/bash_completion.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

namespace longstream::io {
namespace {

// What an option's value completes to, read from its metavar's alternatives ("a|b|FILE.json"):
// lowercase ones are literal words, folder names (DIR, OUT_DIR, META_ROOT) complete folders,
// file names (FILE, OUT, VIDEO, M.safetensors) files; the rest (N, NAME, URL) are typed.
struct ValueCompletion {
  std::vector<std::string> words;
  char compgen_kind = 0;  // 'f' (files), 'd' (folders) or 0 (none)
};

bool has_upper(const std::string& s) {
  return std::any_of(s.begin(), s.end(), [](unsigned char c) { return std::isupper(c) != 0; });
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// NAME.ext: an upper-case stem and a lower-case extension (OUT.json, M.safetensors).
bool is_file_name(const std::string& s) {
  const size_t dot = s.find('.');
  if (dot == 0 || dot == std::string::npos || dot + 1 == s.size()) return false;
  const auto stem_char = [](unsigned char c) { return std::isupper(c) || c == '_'; };
  const auto ext_char = [](unsigned char c) { return std::islower(c) || std::isdigit(c); };
  return std::all_of(s.begin(), s.begin() + long(dot), stem_char) && std::all_of(s.begin() + long(dot) + 1, s.end(), ext_char);
}

ValueCompletion value_completion(const std::string& metavar) {
  ValueCompletion v;
  std::stringstream alternatives(metavar);
  for (std::string alt; std::getline(alternatives, alt, '|');) {
    if (alt.empty()) continue;
    if (!has_upper(alt)) {
      v.words.push_back(alt);
    } else if (alt == "OUT" || alt == "VIDEO" || ends_with(alt, "FILE") || is_file_name(alt)) {
      v.compgen_kind = 'f';  // files include folders
    } else if ((ends_with(alt, "DIR") || ends_with(alt, "ROOT")) && v.compgen_kind == 0) {
      v.compgen_kind = 'd';
    }
  }
  return v;
}

std::string function_name(const std::string& program) {
  std::string name = "_";
  for (unsigned char c : program) name += std::isalnum(c) ? char(c) : '_';
  return name;
}

std::string joined(const std::vector<std::string>& words, char separator = ' ') {
  std::string out;
  for (const auto& w : words) {
    if (!out.empty()) out += separator;
    out += w;
  }
  return out;
}

// `case $prev in ... esac` completing the values of `options`, then the option names.
void write_options(std::ostream& out, const std::string& values_fn, const std::vector<OptionDecl>& options,
                   const std::string& indent) {
  std::vector<std::string> names, typed;
  out << indent << "case $prev in\n";
  for (const auto& o : options) {
    names.push_back(o.name);
    if (o.metavar.empty()) continue;
    const ValueCompletion v = value_completion(o.metavar);
    if (v.words.empty() && v.compgen_kind == 0) {
      typed.push_back(o.name);
      continue;
    }
    out << indent << "  " << o.name << ") " << values_fn << " \"" << joined(v.words) << "\" \"";
    if (v.compgen_kind != 0) out << v.compgen_kind;
    out << "\"; return ;;\n";
  }
  if (!typed.empty()) {
    out << indent << "  " << joined(typed, '|') << ") return ;;  # a value to type\n";
  }
  out << indent << "esac\n";
  names.push_back("--help");
  out << indent << "COMPREPLY=($(compgen -W \"" << joined(names) << "\" -- \"$cur\"))\n";
}

// The head of a script: what made it, and the function completing one value (its name returned).
std::string write_head(std::ostream& out, const std::string& program, const std::string& generator) {
  const std::string values_fn = function_name(program) + "_values";
  out << "# bash completion for " << program << ", generated from its option declarations by `" << generator
      << "`.\n"
      << "# " << values_fn << " WORDS KIND: the words, and files (f) or folders (d) if KIND says so.\n"
      << values_fn << "() {\n"
      << "  local cur=${COMP_WORDS[COMP_CWORD]}\n"
      << "  COMPREPLY=($(compgen -W \"$1\" -- \"$cur\"))\n"
      << "  [[ -n $2 ]] || return 0\n"
      << "  local IFS=$'\\n'\n"
      << "  COMPREPLY+=($(compgen -\"$2\" -- \"$cur\"))\n"
      << "  compopt -o filenames 2>/dev/null\n"
      << "  return 0\n"
      << "}\n";
  return values_fn;
}

}  // namespace

std::vector<OptionDecl> declared_options(const std::function<int(int, char**)>& parse,
                                         const std::vector<std::string>& mode_arguments) {
  std::vector<std::string> storage = mode_arguments;
  storage.push_back("--help");
  std::vector<char*> argv;
  for (auto& s : storage) argv.push_back(s.data());
  try {
    parse(int(argv.size()), argv.data());
  } catch (const HelpRequested& h) {
    return h.options();
  }
  throw std::runtime_error("'" + joined(storage) + "' did not print the help");
}

std::string bash_completion(const std::string& program, const std::vector<CompletedCommand>& commands,
                            const std::vector<std::string>& top_level_words) {
  std::ostringstream out;
  const std::string values_fn = write_head(out, program, program + " completion bash");
  std::vector<std::string> first_words;
  for (const auto& c : commands) first_words.push_back(c.name);
  first_words.insert(first_words.end(), top_level_words.begin(), top_level_words.end());
  out << function_name(program) << "() {\n"
      << "  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]}\n"
      << "  if ((COMP_CWORD == 1)); then\n"
      << "    COMPREPLY=($(compgen -W \"" << joined(first_words) << "\" -- \"$cur\"))\n"
      << "    return 0\n"
      << "  fi\n"
      << "  case ${COMP_WORDS[1]} in\n";
  for (const auto& c : commands) {
    out << "    " << c.name << ")\n";
    write_options(out, values_fn, c.options, "      ");
    out << "      ;;\n";
  }
  out << "  esac\n"
      << "  return 0\n"
      << "}\n"
      << "complete -o default -F " << function_name(program) << " " << program << "\n";
  return out.str();
}

std::string bash_completion(const std::string& program, const std::vector<OptionDecl>& options) {
  std::ostringstream out;
  const std::string values_fn = write_head(out, program, program + " --completion bash");
  out << function_name(program) << "() {\n"
      << "  local cur=${COMP_WORDS[COMP_CWORD]} prev=${COMP_WORDS[COMP_CWORD-1]}\n";
  write_options(out, values_fn, options, "  ");
  out << "  return 0\n"
      << "}\n"
      << "complete -o default -F " << function_name(program) << " " << program << "\n";
  return out.str();
}

}  // namespace longstream::io
