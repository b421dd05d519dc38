#pragma once
// A tiny HTTP client over a plain socket to 127.0.0.1, for tests that must send requests
// exactly as written (path traversal, odd methods, Host headers) and read server-sent
// events; no curl needed.
//
//   auto r = raw_http(port, "GET /../etc/passwd HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
//   r.status == 400
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace longstream::testing {

struct RawResponse {
  int status = 0;  // 0: no status line came
  std::string head, body;
};

// A connected socket to 127.0.0.1:port (throws when refused).
inline int connect_localhost(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::runtime_error("socket() failed");
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(uint16_t(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    throw std::runtime_error("cannot connect to 127.0.0.1:" + std::to_string(port));
  }
  return fd;
}

inline bool send_text(int fd, const std::string& text) {
  size_t sent = 0;
  while (sent < text.size()) {
    const ssize_t n = ::send(fd, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += size_t(n);
  }
  return true;
}

// Reads what arrives within `timeout` (until the peer closes, or `stop(so_far)` is true).
template <class Stop>
std::string read_until(int fd, std::chrono::milliseconds timeout, Stop stop) {
  std::string data;
  const auto end = std::chrono::steady_clock::now() + timeout;
  char buf[65536];
  while (!stop(data)) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, int(left.count())) <= 0) break;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    data.append(buf, size_t(n));
  }
  return data;
}

// Sends `request` as is and reads the whole answer (the request should say Connection: close).
inline RawResponse raw_http(int port, const std::string& request,
                            std::chrono::milliseconds timeout = std::chrono::milliseconds(10000)) {
  const int fd = connect_localhost(port);
  send_text(fd, request);
  const std::string data = read_until(fd, timeout, [](const std::string&) { return false; });
  ::close(fd);
  RawResponse r;
  const size_t split = data.find("\r\n\r\n");
  r.head = data.substr(0, split);
  if (split != std::string::npos) r.body = data.substr(split + 4);
  if (data.rfind("HTTP/1.", 0) == 0 && data.size() > 12) r.status = std::stoi(data.substr(9, 3));
  return r;
}

// GET path with Connection: close.
inline RawResponse http_get(int port, const std::string& path) {
  return raw_http(port, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
                            "\r\nConnection: close\r\n\r\n");
}

// Reads /api/events until `frames` frame events (or the end event) arrived; the data of
// each frame event, parsed. `ended`: whether the end event came.
inline std::vector<nlohmann::json> read_sse_frames(int port, size_t frames, std::chrono::milliseconds timeout,
                                                   bool* ended = nullptr) {
  const int fd = connect_localhost(port);
  send_text(fd, "GET /api/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  const std::string data = read_until(fd, timeout, [&](const std::string& d) {
    size_t n = 0;
    for (size_t p = d.find("event: frame"); p != std::string::npos; p = d.find("event: frame", p + 1)) ++n;
    return n >= frames || d.find("event: end") != std::string::npos;
  });
  ::close(fd);
  std::vector<nlohmann::json> events;
  for (size_t p = data.find("event: frame\ndata: "); p != std::string::npos;
       p = data.find("event: frame\ndata: ", p + 1)) {
    const size_t start = p + 19, end = data.find('\n', start);
    events.push_back(nlohmann::json::parse(data.substr(start, end - start)));
  }
  if (ended) *ended = data.find("event: end") != std::string::npos;
  return events;
}

}  // namespace longstream::testing
