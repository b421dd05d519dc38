#include "engine/stream/session_checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <istream>
#include <span>

#include "engine/convert/crc32.hpp"
#include "engine/stream/batch_refresh.hpp"
#include "engine/stream/stream_session.hpp"
#include "engine/weights/weight_manifest.hpp"
#include "numeric/float16.hpp"

namespace longstream::stream {

namespace {

// --- identity: options, size, model -------------------------------------------------

void write_identity(const CheckpointIdentity& id, CheckpointFile& file) {
  const SessionOptions& o = id.options;
  ByteWriter w;
  w.put<uint8_t>(uint8_t(o.mode));
  w.put<uint8_t>(uint8_t(o.attention));
  w.put<int64_t>(o.window);
  w.put<int64_t>(o.keyframe_stride);
  w.put<int64_t>(o.refresh);
  w.put<int64_t>(o.max_cache_frames);
  w.put<uint8_t>(uint8_t(o.kv_dtype));
  w.put<uint8_t>(o.dense_outputs);
  w.put<uint8_t>(o.timestamps);
  w.put<int64_t>(id.height);
  w.put<int64_t>(id.width);
  file.add("session", w.take());
}

// A cheap fingerprint of the weights: CRC-32 of up to 16 small tensors spread over the
// manifest (biases, norms: a few KiB read back), their names and the parameter count.
// Fine-tuned or converted-again weights change them; equal files always agree.
uint32_t weights_fingerprint(vk::Context& ctx, const model::DeviceWeights& weights) {
  std::vector<std::string> small;
  for (const auto& spec : weights::weight_manifest(weights.config()))
    if (spec.used && spec.numel() <= 4096) small.push_back(spec.name.substr(std::string(weights::kWeightPrefix).size()));
  const size_t step = std::max<size_t>(1, small.size() / 16);
  uint32_t crc = 0;
  auto add = [&](const void* data, size_t n) { crc = convert::crc32(std::span(static_cast<const uint8_t*>(data), n), crc); };
  const int64_t parameters = weights.summary().parameters;
  add(&parameters, sizeof parameters);
  for (size_t i = 0; i < small.size(); i += step) {
    if (!weights.has(small[i])) continue;
    const auto values = weights.get(small[i]).download(ctx);
    add(small[i].data(), small[i].size());
    add(values.data(), values.size() * sizeof(float));
  }
  return crc;
}

void write_model(vk::Context& ctx, const model::DeviceWeights& weights, CheckpointFile& file) {
  ByteWriter w;
  w.put_string(weights.config().to_json());
  w.put_string(weights.summary().dtype);
  w.put<uint32_t>(weights_fingerprint(ctx, weights));
  file.add("model", w.take());
}

void check_model(vk::Context& ctx, const model::DeviceWeights& weights, const CheckpointFile& file) {
  ByteReader r(file.section("model"), "model");
  const std::string config = r.get_string(), dtype = r.get_string();
  const auto fingerprint = r.get<uint32_t>();
  r.finish();
  if (config != weights.config().to_json())
    throw CheckpointError("the checkpoint was written with another model configuration than these weights'");
  if (dtype != weights.summary().dtype)
    throw CheckpointError("the checkpoint was written with weights stored as " + dtype + ", these are " +
                          weights.summary().dtype);
  if (const uint32_t here = weights_fingerprint(ctx, weights); here != fingerprint) {
    char text[96];
    std::snprintf(text, sizeof text, " (fingerprint %08x, these %08x)", fingerprint, here);
    throw CheckpointError(std::string("the checkpoint was written with other weights") + text);
  }
}

// --- the keyframe schedule -----------------------------------------------------------
// Fixed-stride today, so its state is the stride (also in the options). State the
// schedule gains (forced keyframes after a stream gap) is saved and read here.

void write_schedule(const pose::KeyframeSchedule& schedule, CheckpointFile& file) {
  ByteWriter w;
  w.put<int64_t>(schedule.stride());
  w.put_array(schedule.forced().data(), schedule.forced().size());  // keyframes forced after stream gaps
  file.add("schedule", w.take());
}

void read_schedule(pose::KeyframeSchedule& schedule, const CheckpointFile& file) {
  ByteReader r(file.section("schedule"), "schedule");
  const int64_t stride = r.get<int64_t>();
  if (stride != schedule.stride()) r.fail("has another keyframe stride than the session options");
  std::vector<int64_t> forced = r.get_array<int64_t>();
  r.finish();
  try {
    schedule = pose::KeyframeSchedule(stride, std::move(forced));
  } catch (const std::invalid_argument& e) {
    r.fail(std::string("holds impossible forced keyframes (") + e.what() + ")");
  }
}

// --- K/V rings: only the live rows ---------------------------------------------------

// The live rows of a tensor of rows (those the ring's key table reads: anchor, then the
// ring pieces), as floats.
std::vector<float> live_rows(vk::Context& ctx, const graph::DeviceTensor& t, const KvRingState& state) {
  const auto values = t.download(ctx);
  const size_t width = size_t(t.shape()[1]);
  std::vector<float> live;
  for (auto [first, count] : state.ranges())
    live.insert(live.end(), values.begin() + long(first * width), values.begin() + long((first + count) * width));
  return live;
}

// The tensor with `live` in its live rows; the rest is zero, as at session start (kernels
// read only the live rows).
void put_live_rows(vk::Context& ctx, graph::DeviceTensor& t, const KvRingState& state, const std::vector<float>& live) {
  const size_t width = size_t(t.shape()[1]);
  std::vector<float> values(size_t(t.numel()), 0.0f);
  size_t at = 0;
  for (auto [first, count] : state.ranges()) {
    std::copy_n(live.begin() + long(at), size_t(count) * width, values.begin() + long(first * width));
    at += size_t(count) * width;
  }
  t.upload(ctx, values);
}

// A ring's live rows in its dtype: f32, f16, or int8 codes followed by their f32 scales
// (`scales`, the int8 rings' only), so a restored cache holds exactly what was saved.
void write_live_rows(vk::Context& ctx, const graph::DeviceTensor& ring, const graph::DeviceTensor* scales,
                     const KvRingState& state, ByteWriter& w) {
  const std::vector<float> live = live_rows(ctx, ring, state);
  if (ring.dtype() == graph::DType::F32) {
    w.put_array(live.data(), live.size());
  } else if (ring.dtype() == graph::DType::F16) {
    std::vector<uint16_t> half(live.size());
    std::transform(live.begin(), live.end(), half.begin(), numeric::float_to_half);
    w.put_array(half.data(), half.size());
  } else {
    std::vector<int8_t> codes(live.begin(), live.end());
    w.put_array(codes.data(), codes.size());
    const std::vector<float> live_scales = live_rows(ctx, *scales, state);
    w.put_array(live_scales.data(), live_scales.size());
  }
}

void read_live_rows(vk::Context& ctx, graph::DeviceTensor& ring, graph::DeviceTensor* scales, const KvRingState& state,
                    ByteReader& r) {
  int64_t rows = 0;
  for (auto range : state.ranges()) rows += range.second;
  const int64_t count = rows * ring.shape()[1];
  std::vector<float> live;
  if (ring.dtype() == graph::DType::F32) {
    live = r.get_array<float>(count);
  } else if (ring.dtype() == graph::DType::F16) {
    const auto half = r.get_array<uint16_t>(count);
    live.resize(half.size());
    std::transform(half.begin(), half.end(), live.begin(), numeric::half_to_float);
  } else {
    const auto codes = r.get_array<int8_t>(count);
    if (std::any_of(codes.begin(), codes.end(), [](int8_t c) { return c < -127; }))
      r.fail("holds an int8 code of -128");
    live.assign(codes.begin(), codes.end());
    const auto live_scales = r.get_array<float>(rows * scales->shape()[1]);
    if (std::any_of(live_scales.begin(), live_scales.end(), [](float x) { return !(x >= 0.0f && std::isfinite(x)); }))
      r.fail("holds an int8 scale that is negative or not finite");
    put_live_rows(ctx, *scales, state, live_scales);
  }
  put_live_rows(ctx, ring, state, live);
}

void write_occupancy(const KvRingState& ring, ByteWriter& w) {
  const auto o = ring.occupancy();
  w.put<int64_t>(o.anchor_len);
  w.put<int64_t>(o.head);
  w.put<int64_t>(o.len);
}

void read_occupancy(KvRingState& ring, ByteReader& r) {
  KvRingState::Occupancy o;
  o.anchor_len = r.get<int64_t>();
  o.head = r.get<int64_t>();
  o.len = r.get<int64_t>();
  ring.restore(o);
}

}  // namespace

// The one door into the sessions' protected state.
class SessionCheckpoint {
 public:
  static CheckpointFile write(const FrameSession& s) {
    CheckpointFile file;
    write_identity({s.options_, s.geo_.height, s.geo_.width}, file);
    write_model(s.ctx_, s.weights_, file);
    s.write_state(file);
    return file;
  }
  static void read(FrameSession& s, const CheckpointFile& file) { s.read_state(file); }
};

// --- the sessions' state --------------------------------------------------------------

void FrameSession::write_state(CheckpointFile& file) const {
  ByteWriter counters;
  counters.put<int64_t>(pushed_);
  file.add("counters", counters.take());
  write_schedule(schedule_, file);
  ByteWriter chain;
  chain.put_array(chain_.rotations().data(), chain_.size());
  chain.put_array(chain_.translations().data(), chain_.size());
  chain.put_array(chain_.absolutes().data(), chain_.size());
  file.add("pose_chain", chain.take());
}

void FrameSession::read_state(const CheckpointFile& file) {
  ByteReader counters(file.section("counters"), "counters");
  pushed_ = counters.get<int64_t>();
  if (pushed_ < 0) counters.fail("holds a negative frame count");
  counters.finish();
  read_schedule(schedule_, file);
  ByteReader chain(file.section("pose_chain"), "pose_chain");
  auto rotations = chain.get_array<pose::Mat3>();
  auto translations = chain.get_array<pose::Vec3>(int64_t(rotations.size()));
  auto encodings = chain.get_array<pose::PoseEncoding>(int64_t(rotations.size()));
  chain.finish();
  if (int64_t(rotations.size()) > pushed_) chain.fail("holds more poses than frames were pushed");
  chain_ = pose::PoseChain(std::move(rotations), std::move(translations), std::move(encodings));
}

void StreamSession::write_state(CheckpointFile& file) const {
  FrameSession::write_state(file);
  ByteWriter w;
  w.put<int64_t>(segment_start_);
  w.put<int64_t>(keyframes_seen_);
  write_occupancy(agg_ring_, w);
  write_occupancy(pose_ring_, w);
  std::vector<int32_t> segment;
  for (auto [keyframe, ref] : segment_) segment.insert(segment.end(), {keyframe, ref});
  w.put_array(segment.data(), segment.size());
  file.add("stream", w.take());
  ByteWriter agg, pose;
  auto scales = [](const auto& all, size_t i) { return all.empty() ? nullptr : all[i].get(); };
  for (size_t i = 0; i < agg_rings_.size(); ++i)
    write_live_rows(ctx_, *agg_rings_[i], scales(agg_scales_, i), agg_ring_, agg);
  for (size_t i = 0; i < pose_rings_.size(); ++i)
    write_live_rows(ctx_, *pose_rings_[i], scales(pose_scales_, i), pose_ring_, pose);
  file.add("aggregator_rings", agg.take());
  file.add("pose_rings", pose.take());
}

void StreamSession::read_state(const CheckpointFile& file) {
  FrameSession::read_state(file);
  ByteReader r(file.section("stream"), "stream");
  segment_start_ = r.get<int64_t>();
  keyframes_seen_ = r.get<int64_t>();
  read_occupancy(agg_ring_, r);
  read_occupancy(pose_ring_, r);
  const auto segment = r.get_array<int32_t>();
  r.finish();
  if (int64_t(chain_.size()) != pushed_) r.fail("does not hold one pose per frame pushed");
  if (segment_start_ < 0 || segment_start_ > pushed_ || keyframes_seen_ < 0 || segment.size() % 2)
    r.fail("holds impossible counters");
  segment_.clear();
  for (size_t i = 0; i < segment.size(); i += 2) segment_.emplace_back(segment[i], segment[i + 1]);
  ByteReader agg(file.section("aggregator_rings"), "aggregator_rings"), pose(file.section("pose_rings"), "pose_rings");
  auto scales = [](auto& all, size_t i) { return all.empty() ? nullptr : all[i].get(); };
  for (size_t i = 0; i < agg_rings_.size(); ++i)
    read_live_rows(ctx_, *agg_rings_[i], scales(agg_scales_, i), agg_ring_, agg);
  for (size_t i = 0; i < pose_rings_.size(); ++i)
    read_live_rows(ctx_, *pose_rings_[i], scales(pose_scales_, i), pose_ring_, pose);
  agg.finish();
  pose.finish();
}

void BatchRefreshSession::write_state(CheckpointFile& file) const {
  FrameSession::write_state(file);
  ByteWriter w;
  w.put<int64_t>(start_);
  w.put<int64_t>(chunks_done_);
  w.put_array(buffer_.data(), buffer_.size());
  file.add("batch", w.take());
}

void BatchRefreshSession::read_state(const CheckpointFile& file) {
  FrameSession::read_state(file);
  ByteReader r(file.section("batch"), "batch");
  start_ = r.get<int64_t>();
  chunks_done_ = r.get<int64_t>();
  buffer_ = r.get_array<float>();
  r.finish();
  const size_t frame = size_t(3 * geo_.height * geo_.width);
  if (start_ < 0 || start_ > pushed_ || chunks_done_ < 0) r.fail("holds impossible counters");
  if (buffer_.size() % frame || int64_t(buffer_.size() / frame) >= chunk_) r.fail("does not hold less than a chunk of frames");
}

// --- files -----------------------------------------------------------------------------

CheckpointFile checkpoint_of(const FrameSession& session) { return SessionCheckpoint::write(session); }

void save_checkpoint(const FrameSession& session, std::ostream& out) { write_checkpoint(out, checkpoint_of(session)); }

CheckpointIdentity checkpoint_identity(const CheckpointFile& file) {
  ByteReader r(file.section("session"), "session");
  CheckpointIdentity id;
  SessionOptions& o = id.options;
  const auto mode = r.get<uint8_t>(), attention = r.get<uint8_t>();
  o.window = r.get<int64_t>();
  o.keyframe_stride = r.get<int64_t>();
  o.refresh = r.get<int64_t>();
  o.max_cache_frames = r.get<int64_t>();
  const auto kv = r.get<uint8_t>(), dense = r.get<uint8_t>(), timestamps = r.get<uint8_t>();
  id.height = r.get<int64_t>();
  id.width = r.get<int64_t>();
  r.finish();
  if (mode > 1 || attention > 1 || kv > uint8_t(graph::DType::I8) || dense > 1 || timestamps > 1)
    r.fail("holds an unknown setting");
  o.mode = SessionMode(mode);
  o.attention = AttentionMode(attention);
  o.kv_dtype = graph::DType(kv);
  o.dense_outputs = dense;
  o.timestamps = timestamps;
  if (const std::string why = invalid_setting(o); !why.empty()) r.fail("holds invalid settings: " + why);
  if (id.height <= 0 || id.width <= 0) r.fail("holds an impossible input size");
  return id;
}

std::string identity_difference(const CheckpointIdentity& file, const CheckpointIdentity& here) {
  const SessionOptions &a = file.options, &b = here.options;
  auto mode = [](const SessionOptions& o) { return o.mode == SessionMode::Streaming ? "streaming" : "batch"; };
  auto attention = [](const SessionOptions& o) { return o.attention == AttentionMode::Window ? "window" : "causal"; };
  auto on_off = [](bool v) { return v ? "on" : "off"; };
  auto size = [](const CheckpointIdentity& id) { return std::to_string(id.height) + "x" + std::to_string(id.width); };  // as --input-size
  auto differs = [](const std::string& what, const std::string& in_file, const std::string& in_here) {
    return "the checkpoint was written with " + what + " " + in_file + ", this session has " + what + " " + in_here;
  };
  if (a.mode != b.mode) return differs("--mode", mode(a), mode(b));
  if (a.attention != b.attention) return differs("--attention", attention(a), attention(b));
  if (a.window != b.window) return differs("--window", std::to_string(a.window), std::to_string(b.window));
  if (a.keyframe_stride != b.keyframe_stride)
    return differs("--keyframe-stride", std::to_string(a.keyframe_stride), std::to_string(b.keyframe_stride));
  if (a.refresh != b.refresh) return differs("--refresh", std::to_string(a.refresh), std::to_string(b.refresh));
  if (a.max_cache_frames != b.max_cache_frames)
    return differs("--max-cache-frames", std::to_string(a.max_cache_frames), std::to_string(b.max_cache_frames));
  if (a.kv_dtype != b.kv_dtype) return differs("--kv-dtype", graph::dtype_name(a.kv_dtype), graph::dtype_name(b.kv_dtype));
  if (a.dense_outputs != b.dense_outputs)
    return differs("--poses-only", on_off(!a.dense_outputs), on_off(!b.dense_outputs));
  if (file.height != here.height || file.width != here.width)
    return differs("an input size of", size(file), size(here));
  return "";
}

std::unique_ptr<FrameSession> restore_session(vk::Context& ctx, const model::DeviceWeights& weights,
                                              const CheckpointFile& file,
                                              const std::optional<CheckpointIdentity>& expected) {
  CheckpointIdentity id = checkpoint_identity(file);
  if (expected) {
    if (const std::string why = identity_difference(id, *expected); !why.empty()) throw CheckpointError(why);
    id.options.timestamps = expected->options.timestamps;
  }
  check_model(ctx, weights, file);
  std::unique_ptr<FrameSession> session;
  try {
    session = make_session(ctx, weights, id.height, id.width, id.options);
  } catch (const std::invalid_argument& e) {  // a size the model cannot take
    throw CheckpointError(std::string("the checkpoint's session cannot be made: ") + e.what());
  }
  try {
    SessionCheckpoint::read(*session, file);
  } catch (const std::invalid_argument& e) {  // state the session's capacities cannot hold
    throw CheckpointError(std::string("checkpoint state does not fit its session: ") + e.what());
  }
  return session;
}

std::unique_ptr<FrameSession> restore_session(vk::Context& ctx, const model::DeviceWeights& weights, std::istream& in,
                                              const std::optional<CheckpointIdentity>& expected) {
  return restore_session(ctx, weights, read_checkpoint(in), expected);
}

}  // namespace longstream::stream
