#include "cli/foxglove/live_feed.hpp"

namespace longstream::cli::foxglove {

LiveFeed::LiveFeed(const viewer::ServerOptions& server, io::RosFrameOptions messages) : messages_(std::move(messages)) {
  std::vector<const io::RosTopic*> topics;
  for (const io::RosTopic& t : messages_.topics()) topics.push_back(&t);
  server_ = std::make_unique<FoxgloveServer>(server, topics);
}

// Built even with no client subscribed: /trajectory carries every pose so far, so a client
// that connects late gets the whole path.
void LiveFeed::add(const io::FrameResult& result) { server_->publish(messages_.messages(result)); }

void LiveFeed::finish(nlohmann::json& summary) {
  if (summary_.is_null()) {
    server_->publish(messages_.closing_messages());
    server_->stop();
    summary_ = server_->summary();
  }
  summary["foxglove"] = summary_;
}

std::string LiveFeed::final_line() const {
  const nlohmann::json& s = summary_.is_null() ? server_->summary() : summary_;
  return "foxglove feed: " + std::to_string(s["messages_sent"].get<uint64_t>()) + " messages sent to " +
         std::to_string(s["clients"].get<uint64_t>()) + " clients, " +
         std::to_string(s["messages_dropped"].get<uint64_t>()) + " dropped (slow clients)";
}

}  // namespace longstream::cli::foxglove
