#pragma once
// The WebSocket transport of the Foxglove feed: Debian's websocketpp on standalone asio, one
// thread of its own. websocketpp 0.8 does not compile as C++20, so websocket_server.cpp is
// the one file built as C++17 (cli/CMakeLists.txt) and this header needs nothing newer.
//
// Safety rules of the viewer (cli/viewer/viewer_server.hpp): on a loopback address a Host
// header naming another host is refused (403, DNS rebinding); a client that does not offer
// the subprotocol is refused (400); at most kMaxClients at once (503); plain HTTP requests
// get a one-line 400. A port in use is a one-line std::runtime_error from the constructor.
//
// Sending never blocks the caller: each client has a bounded queue of binary messages
// (the oldest dropped and counted when it is full), fed to the socket only while the
// socket's own buffer is short, so a slow or stalled client holds at most a bounded amount
// of memory and costs the caller nothing. Text messages (the protocol's few control
// messages) are never dropped.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace longstream::cli::foxglove {

using ClientId = uint64_t;

struct WebSocketOptions {
  std::string host = "127.0.0.1";
  int port = 0;  // 0: an ephemeral port
  std::string subprotocol;
  // Per client: about 7 frames' messages (9 a frame), a few frames at the full size.
  size_t max_queued_messages = 64;
  size_t max_queued_bytes = size_t(16) << 20;
};

// Called on the server's thread, one at a time.
struct WebSocketHandlers {
  std::function<void(ClientId)> opened;
  std::function<void(ClientId, const std::string&)> text;
  std::function<void(ClientId)> binary;  // the feed takes none
  std::function<void(ClientId)> closed;
};

struct WebSocketCounts {
  uint64_t clients = 0;        // connections accepted since the start
  uint64_t sent = 0;           // binary messages handed to the sockets
  uint64_t dropped = 0;        // binary messages dropped from full queues
};

class WebSocketServer {
 public:
  static constexpr int kMaxClients = 8;

  WebSocketServer(const WebSocketOptions& options, WebSocketHandlers handlers);
  ~WebSocketServer();  // stop(0)
  WebSocketServer(const WebSocketServer&) = delete;
  WebSocketServer& operator=(const WebSocketServer&) = delete;

  int port() const;
  void send_text(ClientId client, std::string text);
  // `header` then `payload` as one binary message; the payload is shared between clients.
  void send_binary(ClientId client, std::string header, std::shared_ptr<const std::vector<uint8_t>> payload);
  WebSocketCounts counts() const;
  // Gives the clients up to `flush_ms` to take what is queued, closes them ("going away"),
  // then stops; returns when the server's thread is done.
  void stop(int flush_ms);

  struct State;

 private:
  std::unique_ptr<State> state_;
};

}  // namespace longstream::cli::foxglove
