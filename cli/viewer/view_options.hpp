#pragma once
// The viewer options of `longstream view` (--port, --host) and `longstream run --view
// [PORT]` (--view-host), checked in one place.
#include <string>
#include <vector>

#include "cli/viewer/viewer_server.hpp"

namespace longstream::cli::viewer {

constexpr int kDefaultPort = 8080;

// Port text ("0" = ephemeral) and host; UsageError-style std::invalid_argument on a bad
// port. Prints one warning line (prefixed by `command`) when the host is not loopback.
ServerOptions server_options(const std::string& command, const std::string& host, const std::string& port);

// `--view` takes an optional port: when the next argument is absent or another option,
// the default port is inserted, so the parser sees `--view 8080`.
std::vector<std::string> with_view_port(int argc, char** argv);

}  // namespace longstream::cli::viewer
