#include "cli/foxglove/foxglove_server.hpp"

#include <chrono>

namespace longstream::cli::foxglove {

namespace {

using nlohmann::json;

// What a client still has at the end of a run: a moment to take it.
constexpr int kFlushAtStopMs = 1000;

json advertisement(uint32_t id, const io::RosTopic& topic) {
  return {{"id", id},
          {"topic", topic.topic},
          {"encoding", "cdr"},
          {"schemaName", topic.schema->name},
          {"schema", topic.schema->definition},
          {"schemaEncoding", "ros2msg"}};
}

// messageData's header: opcode 0x01, the subscription id, the stamp; all little-endian.
std::string message_header(uint32_t subscription, uint64_t stamp_ns) {
  std::string h(13, '\0');
  h[0] = 0x01;
  for (int i = 0; i < 4; ++i) h[size_t(1 + i)] = char((subscription >> (8 * i)) & 0xff);
  for (int i = 0; i < 8; ++i) h[size_t(5 + i)] = char((stamp_ns >> (8 * i)) & 0xff);
  return h;
}

// A JSON number that fits a uint32 (ids), or nothing.
std::optional<uint32_t> id_field(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number_unsigned()) return std::nullopt;
  const uint64_t v = j[key].get<uint64_t>();
  return v <= 0xffffffffu ? std::optional<uint32_t>(uint32_t(v)) : std::nullopt;
}

}  // namespace

FoxgloveServer::FoxgloveServer(const viewer::ServerOptions& options, const std::vector<const io::RosTopic*>& topics,
                               std::string name)
    : host_(options.host),
      name_(std::move(name)),
      session_id_(std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::system_clock::now().time_since_epoch())
                                     .count())) {
  std::vector<Channel> added;
  for (const io::RosTopic* t : topics) channel_of(t, added);
  WebSocketOptions wo;
  wo.host = options.host;
  wo.port = options.port;
  wo.subprotocol = kSubprotocol;
  WebSocketHandlers handlers;
  handlers.opened = [this](ClientId c) { opened(c); };
  handlers.text = [this](ClientId c, const std::string& text) { request(c, text); };
  handlers.binary = [this](ClientId c) { status(c, 2, "this server takes no client messages (no clientPublish)"); };
  handlers.closed = [this](ClientId c) { closed(c); };
  // Held while the transport starts: a client that connects at once waits for transport_.
  std::lock_guard lock(mutex_);
  transport_ = std::make_unique<WebSocketServer>(wo, std::move(handlers));
}

FoxgloveServer::~FoxgloveServer() { stop(); }

std::string FoxgloveServer::url() const {
  const std::string h = host_.find(':') != std::string::npos && host_[0] != '[' ? "[" + host_ + "]" : host_;
  return "ws://" + h + ":" + std::to_string(port());
}

uint32_t FoxgloveServer::channel_of(const io::RosTopic* topic, std::vector<Channel>& added) {
  for (const Channel& c : channels_)
    if (c.topic == topic) return c.id;
  const Channel c{uint32_t(channels_.size() + 1), topic};
  channels_.push_back(c);
  added.push_back(c);
  return c.id;
}

void FoxgloveServer::status(ClientId client, int level, const std::string& message) {
  transport_->send_text(client, json{{"op", "status"}, {"level", level}, {"message", message}}.dump());
}

void FoxgloveServer::opened(ClientId client) {
  std::lock_guard lock(mutex_);
  clients_[client];
  transport_->send_text(client, json{{"op", "serverInfo"},
                                     {"name", name_},
                                     {"capabilities", json::array()},
                                     {"supportedEncodings", json::array()},
                                     {"metadata", json::object()},
                                     {"sessionId", session_id_}}
                                    .dump());
  json channels = json::array();
  for (const Channel& c : channels_) channels.push_back(advertisement(c.id, *c.topic));
  if (!channels.empty()) transport_->send_text(client, json{{"op", "advertise"}, {"channels", channels}}.dump());
}

void FoxgloveServer::closed(ClientId client) {
  std::lock_guard lock(mutex_);
  clients_.erase(client);
}

void FoxgloveServer::request(ClientId client, const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  const std::string op = j.is_object() && j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "";
  std::lock_guard lock(mutex_);
  const auto it = clients_.find(client);
  if (it == clients_.end()) return;
  auto& subscriptions = it->second.subscriptions;
  if (op == "subscribe" && j.contains("subscriptions") && j["subscriptions"].is_array()) {
    for (const json& s : j["subscriptions"]) {
      const auto id = id_field(s, "id"), channel = id_field(s, "channelId");
      if (!id || !channel) {
        status(client, 2, "subscribe: each subscription needs a numeric id and channelId");
      } else if (*channel == 0 || *channel > channels_.size()) {
        status(client, 1, "subscribe: no channel " + std::to_string(*channel));
      } else if (subscriptions.count(*id)) {
        status(client, 2, "subscribe: subscription id " + std::to_string(*id) + " is in use");
      } else {
        bool again = false;
        for (const auto& [sid, ch] : subscriptions) again = again || ch == *channel;
        if (again)
          status(client, 1, "subscribe: channel " + std::to_string(*channel) + " is subscribed already");
        else
          subscriptions[*id] = *channel;
      }
    }
  } else if (op == "unsubscribe" && j.contains("subscriptionIds") && j["subscriptionIds"].is_array()) {
    for (const json& s : j["subscriptionIds"]) {
      if (!s.is_number_unsigned() || !subscriptions.erase(s.get<uint64_t>()))
        status(client, 1, "unsubscribe: no subscription " + s.dump());
    }
  } else if (op == "subscribe" || op == "unsubscribe") {
    status(client, 2, op + ": malformed request");
  } else {
    status(client, 1, op.empty() ? "requests are JSON objects with an \"op\"" : "operation " + op + " is not supported");
  }
}

bool FoxgloveServer::has_subscribers() const {
  std::lock_guard lock(mutex_);
  for (const auto& [id, c] : clients_)
    if (!c.subscriptions.empty()) return true;
  return false;
}

void FoxgloveServer::publish(const std::vector<io::RosMessage>& messages) {
  std::lock_guard lock(mutex_);
  std::vector<Channel> added;
  for (const io::RosMessage& m : messages) {
    const uint32_t channel = channel_of(m.topic, added);
    std::shared_ptr<const std::vector<uint8_t>> payload;  // one copy, shared by the clients
    for (const auto& [client, c] : clients_) {
      for (const auto& [subscription, ch] : c.subscriptions) {
        if (ch != channel) continue;
        if (!payload) payload = std::make_shared<const std::vector<uint8_t>>(m.cdr);
        transport_->send_binary(client, message_header(subscription, m.stamp_ns), payload);
      }
    }
  }
  if (added.empty()) return;
  json channels = json::array();
  for (const Channel& c : added) channels.push_back(advertisement(c.id, *c.topic));
  const std::string text = json{{"op", "advertise"}, {"channels", channels}}.dump();
  for (const auto& [client, c] : clients_) transport_->send_text(client, text);
}

nlohmann::json FoxgloveServer::summary() const {
  const WebSocketCounts n = transport_->counts();
  return {{"url", url()}, {"clients", n.clients}, {"messages_sent", n.sent}, {"messages_dropped", n.dropped}};
}

void FoxgloveServer::stop() {
  if (transport_) transport_->stop(kFlushAtStopMs);
}

}  // namespace longstream::cli::foxglove
