#pragma once
// Splitting a dataset's sequences: over machines (--shard i/n) and over devices
// (--devices all|0,2,...).
#include <cstddef>
#include <string>
#include <vector>

namespace longstream::cli {

struct Shard {
  size_t index = 0, count = 1;  // 0 <= index < count
};

// "i/n" with 0 <= i < n (so a Slurm array 0..n-1 passes $SLURM_ARRAY_TASK_ID/n). Throws
// std::invalid_argument with a message naming the form.
Shard parse_shard(const std::string& text);

// Positions of the sequences shard `s` takes from a list of `total`: k with k % n == i,
// round-robin over the list order (every machine must see the same list). The shards of
// 0..n-1 partition the list and differ in size by at most one.
std::vector<size_t> shard_positions(size_t total, const Shard& s);

// "all" -> 0..available-1; "0,2,2" -> {0, 2, 2} (an index may repeat: two workers on one
// device). Throws std::invalid_argument for a bad list or an index >= available.
std::vector<int> parse_device_list(const std::string& text, size_t available);

}  // namespace longstream::cli
