// longstream: the command-line front end. Every error becomes one clear line on
// stderr and a non-zero exit code (2 for usage errors, 4 for an output that could not be
// written, 1 for everything else).
#include <algorithm>
#include <cstring>
#include <exception>
#include <iostream>

#include "cli/command_registry.hpp"
#include "cli/stop_signal.hpp"
#include "io/formats/file_write.hpp"
#include "io/options/args.hpp"
#include "engine/version.hpp"

namespace longstream::cli {

namespace {

void print_overview(std::ostream& out) {
  auto cmds = commands();
  std::sort(cmds.begin(), cmds.end(), [](auto& a, auto& b) { return a.name < b.name; });
  out << "usage: longstream <command> [options]   (longstream <command> --help)\n\n"
         "LongStream streaming 3D reconstruction on Vulkan.\n\ncommands:\n";
  for (const auto& c : cmds)
    if (!c.hidden) out << "  " << c.name << std::string(12 - std::min<size_t>(c.name.size(), 11), ' ') << c.summary << "\n";
  out << "\n  --version   print the version\n  --help      show this help\n";
}

}  // namespace
}  // namespace longstream::cli

int main(int argc, char** argv) {
  using namespace longstream::cli;
  if (argc < 2) {
    print_overview(std::cerr);
    return 2;
  }
  std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help") {
    print_overview(std::cout);
    return 0;
  }
  if (name == "--version") {
    std::cout << "longstream " << longstream::version() << "\n";
    return 0;
  }
  for (const auto& cmd : commands()) {
    if (cmd.name != name) continue;
    try {
      return cmd.run(argc - 2, argv + 2);
    } catch (const longstream::io::HelpRequested& h) {
      std::cout << h.what();
      return 0;
    } catch (const longstream::io::UsageError& e) {
      std::cerr << "longstream " << name << ": " << e.what() << "\n" << e.usage() << "\n";
      return 2;
    } catch (const longstream::io::WriteFailed& e) {
      std::cerr << "longstream " << name << ": error: " << e.what() << "\n";
      return kExitWriteFailed;
    } catch (const std::exception& e) {
      std::cerr << "longstream " << name << ": error: " << e.what() << "\n";
      return 1;
    }
  }
  std::cerr << "longstream: unknown command '" << name << "'\n"
            << "usage: longstream <command> [options]; 'longstream --help' lists the commands\n";
  return 2;
}
