// longstream-bench: FPS, latency percentiles, time to first frame, memory, per-op GPU
// time and cost vs sequence length for any model file or the released architecture
// with random weights, on any device.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "benchmarks/cost_plot.hpp"
#include "benchmarks/frame_stats.hpp"
#include "io/options/args.hpp"
#include "io/options/bash_completion.hpp"
#include "io/options/device_options.hpp"
#include "io/options/session_options.hpp"
#include "engine/model/builtin_configs.hpp"
#include "engine/stream/frame_session.hpp"
#include "engine/weights/random_weights.hpp"
#include "engine/weights/weight_set.hpp"
#include "runtime/context.hpp"

namespace longstream::bench {
namespace {

using Clock = std::chrono::steady_clock;

struct RunConfig {
  std::string mode;  // stream-causal | stream-window | batch
  stream::SessionOptions options;
  int64_t H = 0, W = 0;  // model input size
};

// "a,b,c" -> {"a", "b", "c"} (empty items dropped).
std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(',', start), text.size());
    if (end > start) items.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return items;
}

uint64_t device_bytes(vk::Context& ctx) {
  return ctx.device_memory().stats().reserved_bytes + ctx.upload_memory().stats().reserved_bytes +
         ctx.readback_memory().stats().reserved_bytes;
}

// A deterministic moving pattern, different every frame.
void synthetic_frame(std::vector<float>& img, int64_t H, int64_t W, int64_t s) {
  for (int64_t c = 0; c < 3; ++c)
    for (int64_t y = 0; y < H; ++y)
      for (int64_t x = 0; x < W; ++x)
        img[size_t((c * H + y) * W + x)] =
            0.5f + 0.4f * std::sin(0.05f * float(x + 2 * s) + 0.3f * float(c)) * std::cos(0.07f * float(y - s));
}

struct GraphMemory {
  uint64_t activation_bytes = 0, naive_bytes = 0, session_bytes = 0, kv_cache_bytes = 0;
};

// Streams up to `frames` frames; with time_limit_s > 0, the last one is the first frame
// (from the third on) that ends after that many seconds of streaming, so a slow device
// still reports figures in a bounded time (`time_limited` tells).
FrameStats run(vk::Context& ctx, const model::DeviceWeights& weights, int64_t H, int64_t W, int64_t frames,
               const RunConfig& rc, bool quiet, GraphMemory& memory, double time_limit_s, bool& time_limited) {
  FrameStats stats;
  time_limited = false;
  auto t_start = Clock::now();
  auto session = stream::make_session(ctx, weights, H, W, rc.options);
  if (const graph::CompiledGraph* g = session->frame_graph()) {  // streaming: one recording, known up front
    memory.activation_bytes = g->activation_bytes();
    memory.naive_bytes = g->plan().naive_bytes;
    memory.session_bytes = session->device_bytes();
    memory.kv_cache_bytes = session->kv_cache_bytes();
  }
  std::vector<float> img(size_t(3 * H * W));
  int64_t done = 0;
  auto last_print = Clock::now();
  auto record = [&](const std::vector<stream::StreamFrame>& out, double ms) {
    for (const auto& f : out) {
      FrameSample s;
      s.frame = f.index;
      s.latency_ms = ms / double(out.size());
      s.gpu_ms = f.gpu_ms;
      s.device_bytes = device_bytes(ctx);
      s.cached_tokens = session->cached_tokens();
      stats.add(s);
      if (done++ == 0)
        stats.set_time_to_first_frame(std::chrono::duration<double, std::milli>(Clock::now() - t_start).count());
    }
    const graph::CompiledGraph* timed = session->last_graph();
    if (rc.options.timestamps && timed && !out.empty()) {
      for (const auto& t : timed->timings()) stats.add_op_time(t.label, t.ms);
      for (const auto& n : timed->graph().nodes())
        if (!n.choice.empty()) stats.add_op_choice(n.label, n.choice);
      stats.add_op_frames(out.size());
    }
    if (!quiet && std::chrono::duration<double>(Clock::now() - last_print).count() > 2.0) {
      last_print = Clock::now();
      std::fprintf(stderr, "  %s: %lld/%lld frames, %.2f FPS\n", rc.mode.c_str(), (long long)done, (long long)frames, stats.fps());
    }
  };
  const auto t_stream = Clock::now();
  for (int64_t s = 0; s < frames; ++s) {
    synthetic_frame(img, H, W, s);
    auto t0 = Clock::now();
    std::vector<stream::StreamFrame> out = session->push(img);
    const bool out_of_time = time_limit_s > 0 && s + 1 >= 3 && s + 1 < frames &&
                             std::chrono::duration<double>(Clock::now() - t_stream).count() > time_limit_s;
    const bool last = s + 1 == frames || out_of_time;
    if (last) {
      auto tail = session->finish();
      out.insert(out.end(), tail.begin(), tail.end());
    }
    record(out, std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (out_of_time) {
      time_limited = true;
      break;
    }
  }
  return stats;
}

void print_table(const std::string& mode, const FrameStats& s) {
  auto j = s.summary();
  std::printf("%s: %zu frames  %.3f FPS  latency p50 %.2f ms  p95 %.2f ms  max %.2f ms  first frame %.1f ms\n", mode.c_str(),
              s.samples().size(), s.fps(), s.percentile(50), s.percentile(95), s.percentile(100),
              double(j["time_to_first_frame_ms"]));
  std::printf("  peak device memory %.1f MiB, peak host memory %.1f MiB\n",
              double(j["peak_device_memory_bytes"]) / 1048576.0, double(j["peak_host_memory_bytes"]) / 1048576.0);
  auto ops = s.op_breakdown();
  if (!ops.empty()) {
    double dispatches = 0;
    for (const auto& o : ops) dispatches += o.dispatches_per_frame;
    std::printf("  GPU time per op (%.0f dispatches per frame; timestamps, over %zu separate profiled frames):\n",
                dispatches, s.op_frames());
    for (size_t i = 0; i < ops.size() && i < 10; ++i)
      std::printf("    %-20s %9.3f ms/frame  %5.1f%%  %6.1f dispatches\n", ops[i].label.c_str(), ops[i].ms_per_frame,
                  100 * ops[i].share, ops[i].dispatches_per_frame);
  }
  if (s.samples().size() >= 2200) {  // flatness: last 1000 frames vs frames 100..1100
    double early = s.median(100, 1100), late = s.median(s.samples().size() - 1000, s.samples().size());
    std::printf("  flatness: median latency frames 100-1100 %.3f ms, last 1000 %.3f ms (ratio %.3f)\n", early, late,
                late / early);
  }
}

int bench_main(int argc, char** argv) {
  io::ArgParser p("longstream-bench", "Benchmark LongStream inference: FPS, latency, memory, per-op GPU time.");
  p.option("--model", "FILE", "model weights (safetensors)")
      .flag("--random-weights", "deterministic random weights instead of a file")
      .option("--config", "released|tiny|FILE.json", "architecture for --random-weights", false, "released")
      .option("--input-size", "HxW[,HxW...]", "model input size (multiples of 14); a comma list runs each", false,
              "154x518")
      .retired("--size", "--size is now --input-size HxW (the model input; `longstream run --size N` is the long side)")
      .option("--frames", "N", "frames to stream", false, "50")
      .option("--mode", "stream-causal|stream-window|batch|cost",
              "what to run: streaming causal or window, batch_refresh (causal), or cost = causal without refresh vs "
              "window with refresh; a comma list of the first three runs each (for every size, on the weights "
              "loaded once)",
              false, "stream-causal");
  io::add_session_options(p);
  io::add_device_options(p);
  p.option("--profile-frames", "N", "frames of a separate run with per-op GPU timestamps (0: none)", false, "3")
      .flag("--no-timestamps", "the same as --profile-frames 0")
      .option("--json", "OUT.json", "write the results as JSON (rewritten after every run, so finished runs survive "
                                    "an interruption)")
      .option("--csv", "OUT.csv",
              "per-frame rows: frame,latency_ms,device_memory_bytes,kv_cache_tokens (several runs: OUT_0.csv, ...)")
      .option("--plot", "OUT.png",
              std::string("cost vs length plot (latency and cache occupancy per frame)") +
                  (cost_plot_available() ? "" : "; not in this build (no OpenCV)"))
      .option("--time-limit", "SECONDS",
              "stop each run after the first frame (from the third on) that ends after this much streaming time, "
              "so a slow device still reports figures (0: no limit)",
              false, "0")
      .flag("--quiet", "no progress lines");
  io::ParsedArgs a = p.parse(argc, argv);
  std::vector<std::pair<int64_t, int64_t>> sizes;
  for (const std::string& item : split_list(a.get("--input-size", "154x518"))) {
    int64_t h = 0, w = 0;
    char tail = 0;
    if (std::sscanf(item.c_str(), "%ldx%ld%c", &h, &w, &tail) != 2 || h < 1 || w < 1)
      throw io::UsageError("--input-size must be HxW (or a comma list of them), e.g. 154x518", p.usage());
    sizes.emplace_back(h, w);
  }
  if (sizes.empty()) throw io::UsageError("--input-size must be HxW, e.g. 154x518", p.usage());
  const int64_t frames = a.get_int("--frames", 50);
  if (frames < 1) throw io::UsageError("--frames must be at least 1", p.usage());
  const std::vector<std::string> modes = split_list(a.get("--mode", "stream-causal"));
  if (modes.empty()) throw io::UsageError("--mode must name a mode", p.usage());
  if (a.has("--plot") && !cost_plot_available())
    throw io::UsageError("--plot: this build has no image support (configured with -DLONGSTREAM_WITH_OPENCV=OFF), "
                          "so it cannot write the PNG; --csv writes the same per-frame figures",
                          p.usage());
  const double time_limit_s = a.get_double("--time-limit", 0);
  if (!(time_limit_s >= 0))
    throw io::UsageError("--time-limit must be a number of seconds, at least 0", p.usage());
  const io::DeviceChoice choice = io::device_choice(a);
  const graph::DType weights_dtype = choice.weights_dtype, kv_dtype = choice.kv_dtype;
  if (a.has("--model") == a.has("--random-weights")) throw io::UsageError("give exactly one of --model and --random-weights", p.usage());

  stream::SessionOptions base = io::session_settings(a);
  // Unlike run, whose inputs have any length (the rings are allocated up front), the bench
  // knows its frame count: by default a run without refresh (--mode cost) keeps them all.
  if (base.max_cache_frames == 0) base.max_cache_frames = frames + 1;
  // Timing runs have no timestamp queries: on some devices (lavapipe) each one flushes
  // the queue, which would slow small frames several times. The op breakdown comes from
  // a separate, short run with timestamps.
  base.timestamps = false;
  const int64_t profile_frames = a.has("--no-timestamps") ? 0 : std::min<int64_t>(frames, a.get_int("--profile-frames", 3));
  if (profile_frames < 0) throw io::UsageError("--profile-frames must be at least 0", p.usage());
  base.kv_dtype = kv_dtype;
  std::vector<RunConfig> runs;
  using stream::AttentionMode;
  using stream::SessionMode;
  const bool cost = std::find(modes.begin(), modes.end(), "cost") != modes.end();
  if (cost && (modes.size() > 1 || sizes.size() > 1))
    throw io::UsageError("--mode cost is one comparison of its own: give it alone, with one --input-size", p.usage());
  for (const auto& [H, W] : sizes) {
    auto add = [&](const std::string& m, SessionMode sm, AttentionMode am, int64_t refresh) {
      RunConfig r{m, base, H, W};
      r.options.mode = sm;
      r.options.attention = am;
      r.options.refresh = refresh;
      io::check_session_options(r.options, a);
      runs.push_back(r);
    };
    for (const std::string& mode : modes) {
      if (mode == "stream-causal") add(mode, SessionMode::Streaming, AttentionMode::Causal, base.refresh);
      else if (mode == "stream-window") add(mode, SessionMode::Streaming, AttentionMode::Window, base.refresh);
      else if (mode == "batch") add(mode, SessionMode::BatchRefresh, AttentionMode::Causal, base.refresh);
      else if (mode == "cost") {
        add("stream-causal, no refresh", SessionMode::Streaming, AttentionMode::Causal, 0);
        add("stream-window, refresh " + std::to_string(base.refresh ? base.refresh : 4), SessionMode::Streaming,
            AttentionMode::Window, base.refresh ? base.refresh : 4);
      } else {
        throw io::UsageError("unknown --mode '" + mode + "'", p.usage());
      }
    }
  }

  vk::Context ctx(io::device_options(choice));
  io::check_dtypes_supported(ctx.device(), choice);
  auto t0 = Clock::now();
  std::unique_ptr<weights::SafetensorsFile> file;
  std::unique_ptr<model::DeviceWeights> weights;
  std::string model_name;
  if (a.has("--model")) {
    file = std::make_unique<weights::SafetensorsFile>(weights::SafetensorsFile::open(a.get("--model")));
    weights = std::make_unique<model::DeviceWeights>(ctx, weights::WeightSet::bind(*file), weights_dtype);
    model_name = a.get("--model");
  } else {
    weights = std::make_unique<model::DeviceWeights>(ctx, model::builtin_config(a.get("--config", "released")), weights_dtype,
                                                     weights::RandomWeights::kDefaultSeed);
    model_name = "random weights (" + a.get("--config", "released") + ")";
  }
  const double load_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("device: %s (%s)\nkernels: %s\n%s (loaded in %.1f s)\n", ctx.device().caps().name.c_str(),
              ctx.device().caps().type_name().c_str(), ctx.device().kernel_policy().describe().c_str(),
              weights->summary().line(ctx.device().caps().name).c_str(), load_s);

  nlohmann::json out;
  out["device"] = ctx.device().caps().name;
  out["device_type"] = ctx.device().caps().type_name();
  for (const auto& [key, value] : ctx.device().kernel_policy().fields()) out["kernels"][key] = value;
  out["model"] = model_name;
  out["weights"] = {{"dtype", graph::dtype_name(weights_dtype)}, {"device_bytes", weights->summary().device_bytes}, {"load_s", load_s}};
  out["kv_dtype"] = graph::dtype_name(kv_dtype);
  out["size"] = {{"height", runs.front().H}, {"width", runs.front().W}};  // the first run's (each run has its own)
  std::vector<FrameStats> results;
  for (const auto& r : runs) {
    const int64_t H = r.H, W = r.W;
    GraphMemory memory;
    bool time_limited = false, unused_limited = false;
    results.push_back(run(ctx, *weights, H, W, frames, r, a.has("--quiet"), memory, time_limit_s, time_limited));
    if (profile_frames > 0) {
      RunConfig profile = r;
      profile.options.timestamps = true;
      GraphMemory unused;
      // Batch mode profiles one whole chunk (a shorter tail is another recording).
      const int64_t chunk = (r.options.refresh - 1) * r.options.keyframe_stride + 1;
      const bool batch = r.options.mode == stream::SessionMode::BatchRefresh;
      const int64_t n = batch ? std::min(frames, std::max(profile_frames, chunk)) : profile_frames;
      results.back().take_ops(run(ctx, *weights, H, W, n, profile, true, unused, time_limit_s, unused_limited));
    }
    print_table(sizes.size() > 1 ? std::to_string(H) + "x" + std::to_string(W) + " " + r.mode : r.mode, results.back());
    auto j = results.back().summary();
    if (memory.activation_bytes) {
      std::printf("  frame graph activations %.1f MiB (%.1f MiB without lifetime reuse); session total %.1f MiB, "
                  "of it K/V caches %.1f MiB (%s)\n",
                  double(memory.activation_bytes) / 1048576.0, double(memory.naive_bytes) / 1048576.0,
                  double(memory.session_bytes) / 1048576.0, double(memory.kv_cache_bytes) / 1048576.0,
                  graph::dtype_name(kv_dtype));
      j["frame_activation_bytes"] = memory.activation_bytes;
      j["frame_activation_bytes_without_reuse"] = memory.naive_bytes;
      j["session_device_bytes"] = memory.session_bytes;
      j["kv_cache_bytes"] = memory.kv_cache_bytes;  // of the session's bytes; the dtype is kv_dtype
    }
    if (time_limited)
      std::printf("  stopped by --time-limit %g s after %zu of %lld frames\n", time_limit_s, results.back().samples().size(),
                  (long long)frames);
    j["frames_requested"] = frames;
    j["time_limited"] = time_limited;
    j["mode"] = r.mode;
    j["size"] = {{"height", H}, {"width", W}};
    j["settings"] = {{"window", r.options.window}, {"refresh", r.options.refresh},
                     {"keyframe_stride", r.options.keyframe_stride}, {"dense_outputs", r.options.dense_outputs}};
    if (a.has("--csv")) {
      std::string path = a.get("--csv");
      if (runs.size() > 1) path = path.substr(0, path.rfind('.')) + "_" + std::to_string(results.size() - 1) + ".csv";
      results.back().write_csv(path);
      j["csv"] = path;
    }
    out["runs"].push_back(j);
    if (a.has("--json")) {  // whole or not at all, even if the process is stopped while writing
      const std::string path = a.get("--json"), tmp = path + ".tmp";
      std::ofstream(tmp) << out.dump(2) << "\n";
      if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot write " + path);
    }
  }
  if (a.has("--plot")) {
    std::vector<CostCurve> curves;
    for (size_t i = 0; i < runs.size(); ++i) curves.push_back({runs[i].mode, &results[i]});
    write_cost_plot(a.get("--plot"), curves,
                    "LongStream cost vs length, " + std::to_string(runs.front().H) + "x" + std::to_string(runs.front().W) +
                        ", " + ctx.device().caps().name);
  }
  return 0;
}

}  // namespace
}  // namespace longstream::bench

int main(int argc, char** argv) {
  try {
    // Hidden: the bash completion script, generated from the options declared above (the build installs it).
    if (argc == 3 && std::string(argv[1]) == "--completion" && std::string(argv[2]) == "bash") {
      std::cout << longstream::io::bash_completion("longstream-bench",
                                                   longstream::io::declared_options(longstream::bench::bench_main));
      return 0;
    }
    return longstream::bench::bench_main(argc - 1, argv + 1);
  } catch (const longstream::io::HelpRequested& h) {
    std::cout << h.what();
    return 0;
  } catch (const longstream::io::UsageError& e) {
    std::cerr << "longstream-bench: " << e.what() << "\n" << e.usage() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "longstream-bench: error: " << e.what() << "\n";
    return 1;
  }
}
