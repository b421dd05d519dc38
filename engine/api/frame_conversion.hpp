#pragma once
// A session's finished frame as the public FrameResult, with the values `longstream run`
// writes (io/writers/sequence_writer.cpp, pose_text_files.cpp, result_line.cpp).
#include <cstdint>
#include <vector>

#include "engine/stream/frame_session.hpp"
#include "longstream/frame_result.hpp"

namespace longstream::api {

// `rgb` is the frame's exported model input (empty: none); dense maps are taken only
// when the frame has them.
FrameResult to_frame_result(stream::StreamFrame&& frame, int height, int width, std::vector<uint8_t>&& rgb);

}  // namespace longstream::api
