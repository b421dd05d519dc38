#pragma once
// The one conversion of a session's finished frame into the writers' record: what the loop
// knew of the frame when it pushed it (its tag) completed with the model's outputs.
#include <chrono>

#include "engine/stream/frame_session.hpp"
#include "io/formats/frame_result.hpp"

namespace longstream::cli {

// What the run loop knows of a frame when it pushes it: the record's source fields (names,
// times, model-input RGB, the user's intrinsics and mask) and when its latency started.
struct FrameTag {
  io::FrameResult result;
  std::chrono::steady_clock::time_point captured_at{};
};

// tag.result with the frame's pose, camera, scale and dense maps moved in.
io::FrameResult finished_result(stream::StreamFrame&& frame, FrameTag&& tag);

}  // namespace longstream::cli
