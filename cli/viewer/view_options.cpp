#include "cli/viewer/view_options.hpp"

#include <charconv>
#include <iostream>
#include <stdexcept>

namespace longstream::cli::viewer {

ServerOptions server_options(const std::string& command, const std::string& host, const std::string& port,
                             const std::string& what) {
  ServerOptions o;
  o.host = host.empty() ? "127.0.0.1" : host;
  int p = -1;
  const auto r = std::from_chars(port.data(), port.data() + port.size(), p);
  if (port.empty() || r.ec != std::errc() || r.ptr != port.data() + port.size() || p < 0 || p > 65535)
    throw std::invalid_argument(what + " port must be 0 (any free port) to 65535 (got '" + port + "')");
  o.port = p;
  if (!is_loopback_host(o.host))
    std::cerr << command << ": warning: " << what << " listens on " << o.host
              << ", not only on this machine: anyone who can reach it can see this run\n";
  return o;
}

std::vector<std::string> with_default_port(std::vector<std::string> args, const std::string& option, int port) {
  for (size_t i = 0; i < args.size(); ++i) {
    if (args[i] != option) continue;
    if (i + 1 == args.size() || args[i + 1].rfind("--", 0) == 0)
      args.insert(args.begin() + std::ptrdiff_t(i) + 1, std::to_string(port));
    ++i;
  }
  return args;
}

std::vector<std::string> with_view_port(int argc, char** argv) {
  return with_default_port(std::vector<std::string>(argv, argv + argc), "--view", kDefaultPort);
}

}  // namespace longstream::cli::viewer
