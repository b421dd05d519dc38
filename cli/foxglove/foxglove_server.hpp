#pragma once
// `longstream run --foxglove [PORT]`: the run's ROS 2 messages (io/writers/ros_frame_messages.*)
// live to Foxglove over its WebSocket protocol, foxglove.websocket.v1 (docs/robotics-live.md):
//   server -> client  serverInfo, advertise (one channel per topic, encoding "cdr",
//                     schemaEncoding "ros2msg"), status (a refused request), binary
//                     messageData (0x01, uint32 subscription id, uint64 stamp ns, CDR body);
//   client -> server  subscribe, unsubscribe (anything else: a status message back).
// The transport (websocket_server.hpp) keeps a bounded queue per client, so publish() never
// waits on a client; what a slow client misses is counted (summary()).
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/foxglove/websocket_server.hpp"
#include "cli/viewer/viewer_server.hpp"
#include "io/formats/ros_message.hpp"

namespace longstream::cli::foxglove {

constexpr int kDefaultPort = 8765;  // Foxglove's default for a WebSocket connection
constexpr const char* kSubprotocol = "foxglove.websocket.v1";

class FoxgloveServer {
 public:
  // Binds and serves; throws std::runtime_error (one line) when it cannot bind. `topics`
  // are advertised from the start (a topic first seen in publish() is advertised then).
  FoxgloveServer(const viewer::ServerOptions& options, const std::vector<const io::RosTopic*>& topics,
                 std::string name = "longstream run");
  ~FoxgloveServer();  // stop()
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  int port() const { return transport_->port(); }
  std::string url() const;  // ws://HOST:PORT
  // Whether any client subscribed to anything: a run builds no messages for nobody.
  bool has_subscribers() const;
  // Queues each message for every client subscribed to its topic; never blocks.
  void publish(const std::vector<io::RosMessage>& messages);
  WebSocketCounts counts() const { return transport_->counts(); }
  // {"url", "clients", "messages_sent", "messages_dropped"} for summary.json.
  nlohmann::json summary() const;
  // Gives the clients a moment to take what is queued, closes them, stops.
  void stop();

 private:
  struct Channel {
    uint32_t id;
    const io::RosTopic* topic;
  };
  struct Client {
    std::map<uint32_t, uint32_t> subscriptions;  // subscription id -> channel id
  };
  void opened(ClientId client);
  void request(ClientId client, const std::string& text);
  void closed(ClientId client);
  uint32_t channel_of(const io::RosTopic* topic, std::vector<Channel>& added);
  void status(ClientId client, int level, const std::string& message);

  std::string host_;
  std::string name_;
  std::string session_id_;
  mutable std::mutex mutex_;  // channels_, clients_
  std::vector<Channel> channels_;
  std::map<ClientId, Client> clients_;
  std::unique_ptr<WebSocketServer> transport_;  // last: its thread calls into the above
};

}  // namespace longstream::cli::foxglove
