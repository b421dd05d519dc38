#pragma once
// The viewer options of `longstream view` (--port, --host) and `longstream run --view
// [PORT]` (--view-host), checked in one place; the Foxglove feed's (`run --foxglove [PORT]`,
// --foxglove-host) follow the same rules.
#include <string>
#include <vector>

#include "cli/viewer/viewer_server.hpp"

namespace longstream::cli::viewer {

constexpr int kDefaultPort = 8080;

// Port text ("0" = ephemeral) and host; UsageError-style std::invalid_argument on a bad
// port. Prints one warning line (prefixed by `command`) when the host is not loopback.
// `what` names the server in both ("the viewer", "the Foxglove feed").
ServerOptions server_options(const std::string& command, const std::string& host, const std::string& port,
                             const std::string& what = "the viewer");

// `option` takes an optional port: when the next argument is absent or another option,
// `port` is inserted, so the parser sees `--view 8080`.
std::vector<std::string> with_default_port(std::vector<std::string> args, const std::string& option, int port);
std::vector<std::string> with_view_port(int argc, char** argv);  // --view, kDefaultPort

}  // namespace longstream::cli::viewer
