#pragma once
// The Host-header rule of the local servers (the viewer, the Foxglove feed): on a loopback
// address only requests naming a loopback host are served, so that a web page on another
// site cannot reach them through DNS rebinding.
#include <string>

namespace longstream::cli::viewer {

inline bool is_loopback_host(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

// The host part of a Host header ("127.0.0.1:8080", "[::1]:80", "localhost").
inline std::string host_name(const std::string& header) {
  if (!header.empty() && header[0] == '[') return header.substr(0, header.find(']') + 1);
  return header.substr(0, header.find(':'));
}

}  // namespace longstream::cli::viewer
