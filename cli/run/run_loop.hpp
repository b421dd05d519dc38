#pragma once
// The run itself: source -> session -> outputs, until the input ends, a live source stalls
// or breaks, or a signal asks to stop; then the summary. `longstream run` parses its
// options into RunSettings and calls run_sequence.
#include "cli/run/run_settings.hpp"
#include "cli/user_frame_inputs.hpp"

namespace longstream::cli {

// Returns the exit code (docs/outputs.md): 0, 1 (a live source broke), 3 (stalled),
// 130/143 (interrupted). Throws on errors before the first frame and on file errors.
int run_sequence(RunSettings settings, UserInputs& user);

}  // namespace longstream::cli
