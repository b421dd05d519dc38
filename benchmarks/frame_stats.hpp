#pragma once
// Per-frame measurements of a benchmark run and their summary.
#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace longstream::bench {

struct FrameSample {
  int64_t frame = 0;
  double latency_ms = 0;        // wall time of the call that produced the frame (per frame in batch mode)
  double gpu_ms = 0;            // device time from timestamps (0 when off)
  uint64_t device_bytes = 0;    // device memory allocated
  int64_t cached_tokens = 0;    // aggregator KV cache occupancy after the frame
};

struct OpShare {
  std::string label;
  double ms_per_frame = 0;
  double share = 0;   // of the summed op time
  double dispatches_per_frame = 0;
};

class FrameStats {
 public:
  void add(const FrameSample& s) { samples_.push_back(s); }
  void add_op_time(const std::string& label, double ms) {
    op_ms_[label] += ms;
    op_count_[label] += 1;
  }
  void add_op_frames(size_t n) { op_frames_ += n; }  // frames whose op times were added
  // A kernel's per-problem choice for an op (graph::Node::choice), listed with the op.
  void add_op_choice(const std::string& label, const std::string& choice) { op_choices_[label].insert(choice); }
  // The op breakdown of another (profiling) run replaces this run's.
  void take_ops(const FrameStats& profile) {
    op_ms_ = profile.op_ms_;
    op_count_ = profile.op_count_;
    op_frames_ = profile.op_frames_;
    op_choices_ = profile.op_choices_;
  }
  void set_time_to_first_frame(double ms) { first_frame_ms_ = ms; }

  const std::vector<FrameSample>& samples() const { return samples_; }
  double percentile(double p, size_t begin = 0, size_t end = SIZE_MAX) const;  // latency_ms
  double median(size_t begin, size_t end) const { return percentile(50, begin, end); }
  double fps() const;
  std::vector<OpShare> op_breakdown() const;  // per profiled frame, largest first
  size_t op_frames() const { return op_frames_; }
  nlohmann::json summary() const;
  void write_csv(const std::string& path) const;

 private:
  std::vector<FrameSample> samples_;
  std::map<std::string, double> op_ms_;
  std::map<std::string, double> op_count_;
  std::map<std::string, std::set<std::string>> op_choices_;
  size_t op_frames_ = 0;
  double first_frame_ms_ = 0;
};

// Peak resident set size of this process (VmHWM), bytes.
uint64_t peak_host_bytes();

}  // namespace longstream::bench
