#pragma once
// Running a sequence frame by frame with one of the official procedures.
//
//   longstream::Session session(model, {.mode = longstream::Mode::Streaming});
//   for (each decoded RGB8 image)
//     for (const longstream::FrameResult& f : session.push_rgb(pixels, width, height)) use(f);
//   for (const longstream::FrameResult& f : session.finish()) use(f);
//
// push_rgb preprocesses as the official loader does (long side to `long_side`, both sides
// snapped to multiples of 14), bit for bit as `longstream run`. The first frame fixes the
// model resolution; a later frame whose preprocessed size differs is an InvalidArgument.
// Streaming sessions return each frame from its own push; batch sessions return whole
// chunks, and finish() the rest.
//
// Ownership: the Session keeps its Model (and Device) alive; it is movable, not copyable.
// Threading: one thread at a time, together with the Device's other users. Calls block
// until the device work they submitted is done.
#include <cstdint>
#include <memory>
#include <vector>

#include "longstream/frame_result.hpp"
#include "longstream/model.hpp"

namespace longstream {

enum class Mode { Streaming, BatchRefresh };  // official streaming_refresh / batch_refresh
enum class Attention { Causal, Window };

// Defaults are the official release's (and `longstream run`'s).
struct SessionOptions {
  Mode mode = Mode::Streaming;
  Attention attention = Attention::Causal;
  int window = 48;            // inference window (frames), window attention and batch chunks
  int keyframe_stride = 8;
  int refresh = 4;            // keyframes per segment including both ends; 0: never refresh
  int max_cache_frames = 0;   // streaming causal without refresh: cache capacity; 0: 64
  Precision kv_cache = Precision::F32;
  bool dense_outputs = true;  // false: poses, intrinsics and scale only (faster)
  int long_side = 518;        // push_rgb's preprocessing
};

class LONGSTREAM_API Session {
 public:
  // Throws InvalidArgument naming the first bad option (as the CLI's usage errors do).
  Session(const Model& model, const SessionOptions& options = {});
  ~Session();
  Session(Session&&) noexcept;
  Session& operator=(Session&&) noexcept;

  // An RGB8 image, rows of width*3 bytes starting `stride` bytes apart (0: tightly packed).
  // The pixels are read before the call returns; the caller keeps ownership.
  std::vector<FrameResult> push_rgb(const uint8_t* pixels, int width, int height, int64_t stride = 0);
  // An already preprocessed image: planar [3, height, width] floats in [0, 1], with height and
  // width multiples of 14.
  std::vector<FrameResult> push_tensor(const float* chw, int height, int width);
  // After the last frame: the frames still pending. No push is allowed afterwards.
  std::vector<FrameResult> finish();

  int64_t frames_pushed() const;
  int height() const;  // model resolution; 0 before the first push
  int width() const;
  uint64_t device_bytes() const;  // device memory the session holds (caches, activations)

  struct State;  // internal

 private:
  std::unique_ptr<State> state_;
};

}  // namespace longstream
