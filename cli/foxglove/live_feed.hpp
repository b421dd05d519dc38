#pragma once
// The run's side of the Foxglove feed: each finished frame as ROS 2 messages
// (io::RosFrameMessages, the same topics and schemas as the MCAP recording) handed to the
// server (foxglove_server.hpp), which queues them per client and never makes the run wait.
//
//   LiveFeed feed(server_options, ros_options);   // listens (before the model loads)
//   feed.add(result);                             // per finished frame
//   feed.finish(summary);                         // last messages, stop, summary["foxglove"]
#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "cli/foxglove/foxglove_server.hpp"
#include "io/formats/frame_result.hpp"
#include "io/writers/ros_frame_messages.hpp"

namespace longstream::cli::foxglove {

class LiveFeed {
 public:
  // Throws std::runtime_error (one line) when it cannot listen.
  LiveFeed(const viewer::ServerOptions& server, io::RosFrameOptions messages);
  std::string url() const { return server_->url(); }
  void add(const io::FrameResult& result);
  uint64_t dropped() const { return server_->counts().dropped; }  // messages slow clients missed
  // Sends the closing messages, gives the clients a moment, disconnects them and writes
  // summary["foxglove"] (clients, messages sent and dropped).
  void finish(nlohmann::json& summary);
  // One line for the end of the run: "foxglove feed: ... dropped ...".
  std::string final_line() const;

 private:
  io::RosFrameMessages messages_;
  std::unique_ptr<FoxgloveServer> server_;
  nlohmann::json summary_;
};

}  // namespace longstream::cli::foxglove
