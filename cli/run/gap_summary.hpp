#pragma once
// summary.json's account of a reconnecting live source's gaps (docs/outputs.md):
//   "reconnects": 2,                  // gaps after which frames came again
//   "gaps": [{"start_time": 1765830000.2, "duration_s": 6.3, "cause": "the stream ended",
//             "attempts": 4, "resumed": true}, ...],
//   "time_without_input_s": 9.1       // the gaps' durations, summed (an unresumed last one too)
#include <vector>

#include <nlohmann/json.hpp>

#include "io/sources/live_source.hpp"

namespace longstream::cli {

void add_gap_summary(nlohmann::json& summary, const std::vector<io::SourceGap>& gaps);

}  // namespace longstream::cli
