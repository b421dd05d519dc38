#include "io/options/session_options.hpp"

namespace longstream::io {

void add_session_options(ArgParser& parser) {
  parser.option("--window", "N", "window in frames (window attention)", false, "48")
      .option("--keyframe-stride", "N", "keyframe every N frames", false, "8")
      .option("--refresh", "N", "keyframes per segment including both ends; 0 = never (streaming)", false, "4")
      .option("--max-cache-frames", "N",
              "cache capacity in frames with --refresh 0 (streaming causal; 24 layers x 2 x P x C values per "
              "frame); 0 = 64 in run, where inputs have any length, and every frame in longstream-bench",
              false, "0")
      .flag("--poses-only", "skip the depth and point heads");
}

void add_procedure_options(ArgParser& parser) {
  parser.option("--mode", "streaming|batch", "streaming_refresh (KV caches) or batch_refresh", false, "batch")
      .option("--attention", "causal|window", "global attention of the session", false, "causal");
}

stream::SessionOptions session_settings(const ParsedArgs& args) {
  stream::SessionOptions o;
  o.window = args.get_int("--window", 48);
  o.keyframe_stride = args.get_int("--keyframe-stride", 8);
  o.refresh = args.get_int("--refresh", 4);
  o.max_cache_frames = args.get_int("--max-cache-frames", 0);
  o.dense_outputs = !args.has("--poses-only");
  return o;
}

stream::SessionOptions session_options(const ParsedArgs& args) {
  stream::SessionOptions o = session_settings(args);
  const std::string mode = args.get("--mode", "batch"), attention = args.get("--attention", "causal");
  if (mode == "streaming") o.mode = stream::SessionMode::Streaming;
  else if (mode == "batch") o.mode = stream::SessionMode::BatchRefresh;
  else throw UsageError("--mode must be streaming or batch, got '" + mode + "'", args.usage());
  if (attention == "causal") o.attention = stream::AttentionMode::Causal;
  else if (attention == "window") o.attention = stream::AttentionMode::Window;
  else throw UsageError("--attention must be causal or window, got '" + attention + "'", args.usage());
  check_session_options(o, args);
  return o;
}

void check_session_options(const stream::SessionOptions& options, const ParsedArgs& args) {
  if (std::string why = stream::invalid_setting(options); !why.empty()) throw UsageError(why, args.usage());
}

const char* mode_name(stream::SessionMode mode) {
  return mode == stream::SessionMode::Streaming ? "streaming" : "batch";
}

const char* attention_name(stream::AttentionMode attention) {
  return attention == stream::AttentionMode::Window ? "window" : "causal";
}

}  // namespace longstream::io
