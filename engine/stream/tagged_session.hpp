#pragma once
// A FrameSession whose frames carry the caller's data: each push takes a tag (a file name,
// the model-input image, capture times, ...) and each finished frame comes back with its
// own tag, however late the session finishes it (batch mode returns whole chunks). Callers
// keep no map of their own.
//
//   stream::TaggedSession<Meta> session(stream::make_session(ctx, weights, H, W, options));
//   for (auto& done : session.push(image, meta)) write(done.frame, done.tag);
//   for (auto& done : session.finish()) write(done.frame, done.tag);
#include <map>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "engine/stream/frame_session.hpp"

namespace longstream::stream {

template <class Tag>
class TaggedSession {
 public:
  struct Finished {
    StreamFrame frame;
    Tag tag;
  };

  explicit TaggedSession(std::unique_ptr<FrameSession> session) : session_(std::move(session)) {}

  // The tag belongs to the frame this push adds (index session().frames_pushed()).
  std::vector<Finished> push(std::span<const float> image, Tag tag) {
    const int64_t index = session_->frames_pushed();
    pending_.emplace(index, std::move(tag));
    try {
      return with_tags(session_->push(image));
    } catch (...) {
      pending_.erase(index);
      throw;
    }
  }
  std::vector<Finished> finish() { return with_tags(session_->finish()); }

  FrameSession& session() { return *session_; }
  const FrameSession& session() const { return *session_; }
  // Frames pushed whose outputs are not final yet (batch: the buffered chunk).
  size_t pending() const { return pending_.size(); }

 private:
  std::vector<Finished> with_tags(std::vector<StreamFrame>&& frames) {
    std::vector<Finished> out;
    out.reserve(frames.size());
    for (auto& f : frames) {
      auto it = pending_.find(f.index);
      Tag tag = it != pending_.end() ? std::move(it->second) : Tag{};
      if (it != pending_.end()) pending_.erase(it);
      out.push_back({std::move(f), std::move(tag)});
    }
    return out;
  }

  std::unique_ptr<FrameSession> session_;
  std::map<int64_t, Tag> pending_;  // pushed, not yet finished
};

}  // namespace longstream::stream
