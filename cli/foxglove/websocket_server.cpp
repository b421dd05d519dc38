// Built as C++17 (websocketpp 0.8's headers are not C++20): include nothing of the
// project's but what is C++17 too.
#define ASIO_STANDALONE
#include "cli/foxglove/websocket_server.hpp"

#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

#include <algorithm>
#include <chrono>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "cli/viewer/host_header.hpp"

namespace longstream::cli::foxglove {

namespace {

using Endpoint = websocketpp::server<websocketpp::config::asio>;
using Handle = websocketpp::connection_hdl;
namespace status = websocketpp::http::status_code;

// A socket's own buffer (websocketpp's unsent bytes) is kept under this: what is beyond it
// waits in the client's queue, where the oldest can still be dropped.
constexpr size_t kSocketHighWater = size_t(256) << 10;
// The kernel's send buffer, small too: a stalled client should not hold seconds of frames.
constexpr int kKernelSendBuffer = 64 * 1024;
constexpr auto kPumpInterval = std::chrono::milliseconds(5);

struct Queued {
  bool binary = false;
  std::string head;  // a text message's whole text
  std::shared_ptr<const std::vector<uint8_t>> payload;
  size_t size() const { return head.size() + (payload ? payload->size() : 0); }
};

struct Client {
  Handle handle;
  std::deque<Queued> queue;
  size_t queued_binary = 0, queued_bytes = 0;
};

void refuse(const Endpoint::connection_ptr& con, status::value code, const std::string& why) {
  con->set_status(code);
  con->set_body(why + "\n");
  con->append_header("Content-Type", "text/plain; charset=utf-8");
}

}  // namespace

struct WebSocketServer::State {
  WebSocketOptions options;
  WebSocketHandlers handlers;
  Endpoint endpoint;
  std::unique_ptr<asio::steady_timer> pump_timer;
  int port = 0;
  std::thread thread;

  mutable std::mutex mutex;  // everything below
  std::map<ClientId, Client> clients;
  std::map<Handle, ClientId, std::owner_less<Handle>> ids;
  ClientId next_id = 1;
  WebSocketCounts counts;
  bool stopping = false;

  std::optional<ClientId> id_of(const Handle& h) {
    std::lock_guard lock(mutex);
    const auto it = ids.find(h);
    return it == ids.end() ? std::nullopt : std::optional<ClientId>(it->second);
  }

  bool validate(const Handle& h) {
    const auto con = endpoint.get_con_from_hdl(h);
    const std::string host = con->get_request_header("Host");
    if (viewer::is_loopback_host(options.host) && !host.empty() &&
        !viewer::is_loopback_host(viewer::host_name(host))) {
      refuse(con, status::forbidden, "this feed serves only its own host names");
      return false;
    }
    const auto& offered = con->get_requested_subprotocols();
    if (std::find(offered.begin(), offered.end(), options.subprotocol) == offered.end()) {
      refuse(con, status::bad_request, "this server speaks the " + options.subprotocol + " subprotocol only");
      return false;
    }
    {
      std::lock_guard lock(mutex);
      if (clients.size() >= size_t(kMaxClients) || stopping) {
        refuse(con, status::service_unavailable, "too many clients at once");
        return false;
      }
    }
    con->select_subprotocol(options.subprotocol);
    return true;
  }

  void opened(const Handle& h) {
    ClientId id = 0;
    {
      std::lock_guard lock(mutex);
      id = next_id++;
      clients[id].handle = h;
      ids[h] = id;
      ++counts.clients;
    }
    if (handlers.opened) handlers.opened(id);
  }

  void closed(const Handle& h) {
    std::optional<ClientId> id;
    {
      std::lock_guard lock(mutex);
      const auto it = ids.find(h);
      if (it == ids.end()) return;  // refused in the handshake: never opened
      id = it->second;
      clients.erase(it->second);
      ids.erase(it);
    }
    if (handlers.closed) handlers.closed(*id);
  }

  void received(const Handle& h, const Endpoint::message_ptr& message) {
    const auto id = id_of(h);
    if (!id) return;
    if (message->get_opcode() == websocketpp::frame::opcode::text) {
      if (handlers.text) handlers.text(*id, message->get_payload());
    } else if (handlers.binary) {
      handlers.binary(*id);
    }
  }

  void enqueue(ClientId client, Queued q) {
    std::lock_guard lock(mutex);
    const auto it = clients.find(client);
    if (it == clients.end()) return;
    Client& c = it->second;
    if (q.binary) {
      // Full: the oldest binary messages go (text ones are the protocol's, never dropped).
      while (c.queued_binary && (c.queued_binary >= options.max_queued_messages ||
                                 c.queued_bytes + q.size() > options.max_queued_bytes)) {
        const auto oldest = std::find_if(c.queue.begin(), c.queue.end(), [](const Queued& e) { return e.binary; });
        c.queued_bytes -= oldest->size();
        --c.queued_binary;
        c.queue.erase(oldest);
        ++counts.dropped;
      }
      ++c.queued_binary;
      c.queued_bytes += q.size();
    }
    c.queue.push_back(std::move(q));
  }

  // On the server's thread: moves queued messages into the sockets that have room.
  void pump() {
    std::lock_guard lock(mutex);
    for (auto& [id, c] : clients) {
      websocketpp::lib::error_code ec;
      const auto con = endpoint.get_con_from_hdl(c.handle, ec);
      if (ec || con->get_state() != websocketpp::session::state::open) continue;
      while (!c.queue.empty() && con->get_buffered_amount() < kSocketHighWater) {
        Queued& q = c.queue.front();
        const auto op = q.binary ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text;
        const auto message = con->get_message(op, q.size());
        message->append_payload(q.head);
        if (q.payload) message->append_payload(q.payload->data(), q.payload->size());
        if (con->send(message)) break;  // closing: the close handler drops the client
        if (q.binary) {
          --c.queued_binary;
          c.queued_bytes -= q.size();
          ++counts.sent;
        }
        c.queue.pop_front();
      }
    }
  }

  void schedule_pump() {
    pump_timer->expires_after(kPumpInterval);
    pump_timer->async_wait([this](const asio::error_code& ec) {
      if (ec) return;  // cancelled: stopping
      pump();
      schedule_pump();
    });
  }

  bool queues_empty() const {
    std::lock_guard lock(mutex);
    for (const auto& [id, c] : clients)
      if (!c.queue.empty()) return false;
    return true;
  }
};

WebSocketServer::WebSocketServer(const WebSocketOptions& options, WebSocketHandlers handlers)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.options = options;
  s.handlers = std::move(handlers);
  if (options.port < 0 || options.port > 65535) throw std::runtime_error("port must be 0 to 65535");
  Endpoint& e = s.endpoint;
  e.clear_access_channels(websocketpp::log::alevel::all);
  e.clear_error_channels(websocketpp::log::elevel::all);
  e.init_asio();
  // SO_REUSEADDR alone: a restarted run rebinds at once, a port in use is still refused.
  e.set_reuse_addr(true);
  e.set_max_message_size(64 * 1024);  // a client sends only small JSON requests
  e.set_close_handshake_timeout(1000);
  State* st = &s;
  // After the accept: the socket is open only then.
  e.set_tcp_post_init_handler([st](Handle h) {
    asio::error_code ignored;
    auto& socket = st->endpoint.get_con_from_hdl(h)->get_socket();
    socket.set_option(asio::socket_base::send_buffer_size(kKernelSendBuffer), ignored);
    socket.set_option(asio::ip::tcp::no_delay(true), ignored);
  });
  e.set_validate_handler([st](Handle h) { return st->validate(h); });
  e.set_open_handler([st](Handle h) { st->opened(h); });
  e.set_close_handler([st](Handle h) { st->closed(h); });
  e.set_fail_handler([st](Handle h) { st->closed(h); });
  e.set_message_handler([st](Handle h, Endpoint::message_ptr m) { st->received(h, m); });
  e.set_http_handler([st](Handle h) {
    refuse(st->endpoint.get_con_from_hdl(h), status::bad_request,
           "a Foxglove WebSocket server (" + st->options.subprotocol + "): connect Foxglove to ws://HOST:PORT");
  });
  websocketpp::lib::error_code ec;
  e.listen(options.host, std::to_string(options.port), ec);
  if (!ec) e.start_accept(ec);
  asio::error_code port_ec;
  if (!ec) s.port = e.get_local_endpoint(port_ec).port();
  if (ec || port_ec)
    throw std::runtime_error("cannot listen on " + options.host + ":" + std::to_string(options.port) +
                             " (in use, or not an address of this machine)");
  s.pump_timer = std::make_unique<asio::steady_timer>(e.get_io_service());
  s.schedule_pump();
  s.thread = std::thread([st] {
    // A handler that throws (out of memory, say) loses its request, not the feed.
    for (;;) {
      try {
        st->endpoint.run();
        return;
      } catch (const std::exception&) {
      }
    }
  });
}

WebSocketServer::~WebSocketServer() { stop(0); }

int WebSocketServer::port() const { return state_->port; }

void WebSocketServer::send_text(ClientId client, std::string text) {
  state_->enqueue(client, Queued{false, std::move(text), nullptr});
}

void WebSocketServer::send_binary(ClientId client, std::string header,
                                  std::shared_ptr<const std::vector<uint8_t>> payload) {
  state_->enqueue(client, Queued{true, std::move(header), std::move(payload)});
}

WebSocketCounts WebSocketServer::counts() const {
  std::lock_guard lock(state_->mutex);
  return state_->counts;
}

void WebSocketServer::stop(int flush_ms) {
  State& s = *state_;
  if (!s.thread.joinable()) return;
  const auto until = [](int ms) { return std::chrono::steady_clock::now() + std::chrono::milliseconds(ms); };
  for (const auto end = until(flush_ms); !s.queues_empty() && std::chrono::steady_clock::now() < end;)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  State* st = &s;
  asio::post(s.endpoint.get_io_service(), [st] {
    websocketpp::lib::error_code ignored;
    st->endpoint.stop_listening(ignored);
    std::lock_guard lock(st->mutex);
    st->stopping = true;
    for (auto& [id, c] : st->clients) st->endpoint.close(c.handle, websocketpp::close::status::going_away, "the run ended", ignored);
  });
  // A client that answers the close goes at once; a stalled one is cut when the loop stops.
  for (const auto end = until(1000); std::chrono::steady_clock::now() < end;) {
    {
      std::lock_guard lock(s.mutex);
      if (s.stopping && s.clients.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  s.endpoint.stop();
  s.thread.join();
}

}  // namespace longstream::cli::foxglove
