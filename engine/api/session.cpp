// longstream::Session (longstream/session.hpp) over stream::FrameSession: the session starts
// at the first frame (which fixes the model resolution); push_rgb preprocesses exactly as
// `longstream run` does (official_resize, then to_model_input_chw).
#include <cmath>
#include <string>

#include "engine/api/api_state.hpp"
#include "engine/api/frame_conversion.hpp"
#include "engine/preprocess/model_input_rgb8.hpp"
#include "engine/preprocess/official_loader.hpp"
#include "engine/stream/frame_session.hpp"
#include "engine/stream/tagged_session.hpp"
#include "longstream/session.hpp"

namespace longstream {

struct Session::State {
  Model model;  // first: the session's device memory is released before the weights
  stream::SessionOptions options;
  int long_side = preprocess::kDefaultLongSide;
  // Made by the first push; each frame's tag is its RGB model input (empty: none kept).
  std::unique_ptr<stream::TaggedSession<std::vector<uint8_t>>> session;
  bool finished = false;
  std::string failure;  // set when the engine failed mid-frame: the session is unusable
};

namespace {

stream::SessionOptions engine_options(const SessionOptions& o) {
  stream::SessionOptions e;
  e.mode = o.mode == Mode::BatchRefresh ? stream::SessionMode::BatchRefresh : stream::SessionMode::Streaming;
  e.attention = o.attention == Attention::Window ? stream::AttentionMode::Window : stream::AttentionMode::Causal;
  e.window = o.window;
  e.keyframe_stride = o.keyframe_stride;
  e.refresh = o.refresh;
  e.max_cache_frames = o.max_cache_frames;
  e.kv_dtype = o.kv_cache == Precision::F16 ? graph::DType::F16 : graph::DType::F32;
  e.dense_outputs = o.dense_outputs;
  return e;
}

std::string size_text(int height, int width) { return std::to_string(height) + "x" + std::to_string(width); }

Session::State& usable(const std::unique_ptr<Session::State>& state) {
  if (!state) throw Error("session: used after being moved from");
  if (!state->failure.empty()) throw Error("session: unusable after an earlier error (" + state->failure + ")");
  return *state;
}

Session::State& pushable(const std::unique_ptr<Session::State>& state) {
  Session::State& s = usable(state);
  if (s.finished) throw Error("session: push after finish()");
  return s;
}

// Runs engine work; an engine failure leaves the session unusable (its caches may hold
// part of a frame), and is rethrown as the public exception.
template <class F>
auto engine_call(Session::State& s, F&& work) {
  try {
    return work();
  } catch (const std::exception& e) {
    s.failure = e.what();
    api::rethrow_translated("session");
  }
}

std::vector<FrameResult> results(Session::State& s,
                                 std::vector<stream::TaggedSession<std::vector<uint8_t>>::Finished>&& frames) {
  const auto& geo = s.session->session().geometry();
  std::vector<FrameResult> out;
  out.reserve(frames.size());
  for (auto& f : frames)
    out.push_back(api::to_frame_result(std::move(f.frame), int(geo.height), int(geo.width), std::move(f.tag)));
  return out;
}

// The checked push of one model input; `rgb` is kept for its FrameResult.
std::vector<FrameResult> push_model_input(Session::State& s, const std::vector<float>& chw, int height, int width,
                                          std::vector<uint8_t>&& rgb) {
  if (!s.session) {
    try {
      s.session = std::make_unique<stream::TaggedSession<std::vector<uint8_t>>>(stream::make_session(
          s.model.device().state()->ctx, *s.model.state()->weights, height, width, s.options));
    } catch (...) {
      api::rethrow_translated("session");
    }
  } else if (const auto& geo = s.session->session().geometry(); height != geo.height || width != geo.width) {
    throw InvalidArgument("session: frame " + std::to_string(s.session->session().frames_pushed()) + " is " +
                          size_text(height, width) + " after preprocessing, the session's frames are " +
                          size_text(int(geo.height), int(geo.width)));
  }
  if (!s.options.dense_outputs) rgb.clear();
  return results(s, engine_call(s, [&] { return s.session->push(chw, std::move(rgb)); }));
}

}  // namespace

Session::Session(const Model& model, const SessionOptions& options) {
  stream::SessionOptions o = engine_options(options);
  if (!model.state()) throw InvalidArgument("session: no model");
  if (std::string why = stream::invalid_setting(o); !why.empty()) throw InvalidArgument("session: " + why);
  if (options.long_side < preprocess::kPatchSize)
    throw InvalidArgument("session: long_side must be at least " + std::to_string(preprocess::kPatchSize) + ", got " +
                          std::to_string(options.long_side));
  const vk::Device& device = model.device().state()->ctx.device();
  try {
    if (o.kv_dtype == graph::DType::F16 && o.mode == stream::SessionMode::Streaming)
      device.require_fp16("f16 K/V caches", "Precision::F32");
  } catch (...) {
    api::rethrow_translated("session");
  }
  state_ = std::make_unique<State>(State{model, o, options.long_side, nullptr, false, ""});
}

Session::~Session() = default;
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;

std::vector<FrameResult> Session::push_rgb(const uint8_t* pixels, int width, int height, int64_t stride) {
  State& s = pushable(state_);
  if (!pixels) throw InvalidArgument("session: push_rgb: no pixels");
  if (width <= 0 || height <= 0)
    throw InvalidArgument("session: push_rgb: image size " + std::to_string(width) + "x" + std::to_string(height) +
                          " (width x height) must be positive");
  const int64_t row = int64_t(width) * 3;
  if (stride == 0) stride = row;
  if (stride < row)
    throw InvalidArgument("session: push_rgb: stride " + std::to_string(stride) + " is less than width * 3 = " +
                          std::to_string(row));
  preprocess::RgbImage final_rgb;
  try {
    preprocess::RgbImage image(width, height);
    for (int y = 0; y < height; ++y)
      std::copy(pixels + y * stride, pixels + y * stride + row, image.row(y));
    final_rgb = preprocess::official_resize(image, s.long_side);
  } catch (...) {
    api::rethrow_translated("session: push_rgb");
  }
  const std::vector<float> chw = preprocess::to_model_input_chw(final_rgb);
  std::vector<uint8_t> rgb;
  if (s.options.dense_outputs) rgb = preprocess::rgb8_from_model_input(chw, final_rgb.height, final_rgb.width);
  return push_model_input(s, chw, final_rgb.height, final_rgb.width, std::move(rgb));
}

std::vector<FrameResult> Session::push_tensor(const float* chw, int height, int width) {
  State& s = pushable(state_);
  if (!chw) throw InvalidArgument("session: push_tensor: no values");
  if (height <= 0 || width <= 0 || height % preprocess::kPatchSize || width % preprocess::kPatchSize)
    throw InvalidArgument("session: push_tensor: size " + size_text(height, width) +
                          " (height x width) must be positive multiples of " + std::to_string(preprocess::kPatchSize));
  const size_t n = 3 * size_t(height) * size_t(width);
  std::vector<float> values(chw, chw + n);
  for (size_t i = 0; i < n; ++i)
    if (!(values[i] >= 0.0f && values[i] <= 1.0f))
      throw InvalidArgument("session: push_tensor: value " + std::to_string(i) + " is " + std::to_string(values[i]) +
                            ", outside [0, 1]");
  return push_model_input(s, values, height, width, {});
}

std::vector<FrameResult> Session::finish() {
  State& s = usable(state_);
  if (s.finished) throw Error("session: finish() called twice");
  s.finished = true;
  if (!s.session) return {};
  return results(s, engine_call(s, [&] { return s.session->finish(); }));
}

int64_t Session::frames_pushed() const {
  return state_ && state_->session ? state_->session->session().frames_pushed() : 0;
}

int Session::height() const {
  return state_ && state_->session ? int(state_->session->session().geometry().height) : 0;
}

int Session::width() const { return state_ && state_->session ? int(state_->session->session().geometry().width) : 0; }

uint64_t Session::device_bytes() const {
  return state_ && state_->session ? state_->session->session().device_bytes() : 0;
}

}  // namespace longstream
