#include "benchmarks/frame_stats.hpp"

#include <algorithm>
#include <fstream>
#include <stdexcept>

namespace longstream::bench {

double FrameStats::percentile(double p, size_t begin, size_t end) const {
  end = std::min(end, samples_.size());
  if (begin >= end) return 0;
  std::vector<double> v;
  for (size_t i = begin; i < end; ++i) v.push_back(samples_[i].latency_ms);
  std::sort(v.begin(), v.end());
  double pos = p / 100.0 * double(v.size() - 1);
  size_t lo = size_t(pos), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (pos - double(lo));
}

double FrameStats::fps() const {
  double total = 0;
  for (const auto& s : samples_) total += s.latency_ms;
  return total > 0 ? double(samples_.size()) / (total / 1000.0) : 0;
}

std::vector<OpShare> FrameStats::op_breakdown() const {
  const size_t frames_timed = op_frames_;
  std::vector<OpShare> out;
  double total = 0;
  for (const auto& [label, ms] : op_ms_) total += ms;
  for (const auto& [label, ms] : op_ms_) {
    OpShare s;
    s.label = label;
    s.ms_per_frame = frames_timed ? ms / double(frames_timed) : 0;
    s.share = total > 0 ? ms / total : 0;
    s.dispatches_per_frame = frames_timed ? op_count_.at(label) / double(frames_timed) : 0;
    out.push_back(s);
  }
  std::sort(out.begin(), out.end(), [](const OpShare& a, const OpShare& b) { return a.ms_per_frame > b.ms_per_frame; });
  return out;
}

nlohmann::json FrameStats::summary() const {
  nlohmann::json j;
  j["frames"] = samples_.size();
  j["fps"] = fps();
  j["latency_ms"] = {{"p50", percentile(50)}, {"p95", percentile(95)}, {"max", percentile(100)}};
  j["time_to_first_frame_ms"] = first_frame_ms_;
  uint64_t peak_device = 0;
  for (const auto& s : samples_) peak_device = std::max(peak_device, s.device_bytes);
  j["peak_device_memory_bytes"] = peak_device;
  j["peak_host_memory_bytes"] = peak_host_bytes();
  nlohmann::json ops = nlohmann::json::array();
  for (const auto& o : op_breakdown()) {
    ops.push_back({{"op", o.label}, {"ms_per_frame", o.ms_per_frame}, {"share", o.share},
                   {"dispatches_per_frame", o.dispatches_per_frame}});
    if (auto c = op_choices_.find(o.label); c != op_choices_.end()) ops.back()["choices"] = c->second;
  }
  j["ops"] = ops;
  j["ops_profiled_frames"] = op_frames_;
  return j;
}

void FrameStats::write_csv(const std::string& path) const {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << "frame,latency_ms,device_memory_bytes,kv_cache_tokens\n";
  for (const auto& s : samples_)
    out << s.frame << "," << s.latency_ms << "," << s.device_bytes << "," << s.cached_tokens << "\n";
}

uint64_t peak_host_bytes() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

}  // namespace longstream::bench
