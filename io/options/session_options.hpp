#pragma once
// The session settings of `longstream run` and `longstream-bench`, declared only here: one
// set of defaults (the official release's) and one validation (stream::invalid_setting,
// raised as a usage error before any device work).
#include "io/options/args.hpp"
#include "engine/stream/frame_session.hpp"

namespace longstream::io {

// --window, --keyframe-stride, --refresh, --max-cache-frames, --poses-only.
void add_session_options(ArgParser& parser);
// --mode streaming|batch and --attention causal|window: run's choice of procedure. (The
// bench's own --mode names what it measures and maps onto the same SessionOptions fields.)
void add_procedure_options(ArgParser& parser);

// add_session_options' values; mode and attention at their defaults, not yet checked.
// max_cache_frames 0 (the default) is resolved by the caller: run leaves it to the
// session (64 frames), the bench sizes the caches for all its frames.
stream::SessionOptions session_settings(const ParsedArgs& args);
// add_session_options' and add_procedure_options' values, checked.
stream::SessionOptions session_options(const ParsedArgs& args);
// UsageError naming the first bad setting.
void check_session_options(const stream::SessionOptions& options, const ParsedArgs& args);

// The --mode / --attention names of run (summary.json records them).
const char* mode_name(stream::SessionMode mode);
const char* attention_name(stream::AttentionMode attention);

}  // namespace longstream::io
