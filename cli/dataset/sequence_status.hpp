#pragma once
// Whether a `longstream run` output folder holds a complete sequence: what `run --dataset`
// resumes by.
#include <string>

namespace longstream::cli {

// summary.json (written last) exists and parses, with a frame count, and does not say the
// run stopped early: `interrupted` absent or false, `stop_reason` absent or "end of input"
// / "max frames" (a signal or a source error also leaves a summary.json).
bool run_output_complete(const std::string& dir);

}  // namespace longstream::cli
