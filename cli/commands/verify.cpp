// longstream verify: runs every procedure a golden-format IO file holds, with the
// settings recorded in it, and compares each output with its reference.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <regex>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"
#include "io/options/device_options.hpp"
#include "engine/eval/tolerance.hpp"
#include "engine/stream/procedures.hpp"
#include "engine/weights/model_config.hpp"
#include "engine/weights/weight_set.hpp"
#include "runtime/context.hpp"

namespace longstream::cli {
namespace {

// An integer setting `key=N` in the procedure's recorded official call, if present.
int64_t recorded_setting(const std::string& call, const std::string& key, int64_t fallback) {
  std::smatch m;
  if (std::regex_search(call, m, std::regex(key + "=(\\d+)"))) return std::stoll(m[1].str());
  return fallback;
}

int run_verify(int argc, char** argv) {
  io::ArgParser parser("longstream verify",
                   "Run every procedure of a golden-format IO file (full/, batch_refresh/, stream_causal/,\n"
                   "stream_window/) with the settings it records, and compare each output with its reference\n"
                   "at |x - ref| <= 3e-5 max|ref| + 3e-5 |ref|. Exit 0 only if everything passes (f32 weights).\n"
                   "With f16 weights, f16 K/V caches or a cooperative-matrix GEMM (f16 inputs) the errors are\n"
                   "reported, not failed, unless --max-error bounds them.");
  parser.option("--weights", "W.safetensors", "model weights with their config", true)
      .option("--io", "IO.safetensors", "inputs and reference outputs", true)
      .option("--dump", "OUT.safetensors", "also write every computed output under the reference names")
      .option("--max-error", "E",
              "also fail when an output's max |x - ref| / max|ref| exceeds E (makes f16 runs decisive, e.g. 1e-2)");
  io::add_device_options(parser);
  io::ParsedArgs args = parser.parse(argc, argv);
  io::DeviceChoice choice = io::device_choice(args);
  const double max_error = args.has("--max-error") ? args.get_double("--max-error", 0) : 0;
  if (args.has("--max-error") && !(max_error > 0 && max_error < 1))
    throw io::UsageError("--max-error must be a number in (0, 1), got '" + args.get("--max-error") + "'", args.usage());

  auto wfile = weights::SafetensorsFile::open(args.get("--weights"));
  auto set = weights::WeightSet::bind(wfile);
  if (!set.warning().empty()) std::cerr << set.warning() << "\n";
  auto io = weights::SafetensorsFile::open(args.get("--io"));
  if (!io.has("images")) throw std::runtime_error(args.get("--io") + ": no 'images' tensor");
  const auto& shape = io.tensor("images").shape;
  if (shape.size() != 4 || shape[1] != 3) throw std::runtime_error(args.get("--io") + ": 'images' must be [S, 3, H, W]");
  const int64_t S = shape[0], H = shape[2], W = shape[3];
  auto images = io.to_f32("images");

  vk::Context ctx(device_options(choice));
  io::check_dtypes_supported(ctx.device(), choice);
  model::DeviceWeights weights(ctx, set, choice.weights_dtype);
  std::cout << weights.summary().line(ctx.device().caps().name) << "\n";

  // Settings: the IO file's config (if any), then the recorded official calls.
  weights::ModelConfig cfg = set.config();
  if (io.metadata().count("config")) cfg = weights::ModelConfig::parse(io.metadata().at("config"));
  std::string procedures_json = io.metadata().count("procedures") ? io.metadata().at("procedures") : "";
  stream::ProcedureSettings settings;
  if (io.has("is_keyframe"))
    for (float v : io.to_f32("is_keyframe")) settings.is_keyframe.push_back(int(v));
  if (io.has("keyframe_indices"))
    for (float v : io.to_f32("keyframe_indices")) settings.keyframe_indices.push_back(int(v));

  settings.kv_dtype = choice.kv_dtype;
  // The cooperative-matrix GEMMs round their inputs to f16, whatever the weights' dtype;
  // flash attention rounds Q, K, V and the softmax weights to f16 (its fragments' inputs).
  const vk::KernelPolicy& policy = ctx.device().kernel_policy();
  const bool f16_gemm =
      policy.gemm == vk::GemmKernel::CooperativeMatrix || policy.gemm == vk::GemmKernel::CooperativeMatrixEmulated;
  const bool f16_attention =
      policy.attention == vk::AttentionKernel::Flash || policy.attention == vk::AttentionKernel::FlashEmulated;
  // Reduced precision somewhere: the f32 tolerance is reported, only --max-error fails.
  const bool int8_weights = choice.weights_dtype == graph::DType::I8;
  const bool int8_kv = choice.kv_dtype == graph::DType::I8;
  const bool f16 = choice.weights_dtype == graph::DType::F16 || choice.kv_dtype == graph::DType::F16 || f16_gemm ||
                   f16_attention || int8_weights || int8_kv;
  weights::SafetensorsWriter dump;
  bool all_ok = true, any = false, within_max = true;
  std::printf("%-40s %12s %12s  %s\n", "output", "max abs err", "max rel err", "result");
  for (const auto& proc : stream::procedure_names()) {
    if (!io.has(proc + "/rel_pose_enc")) continue;
    any = true;
    auto call = [&] {
      std::smatch m;
      std::regex re("\"" + proc + "\"\\s*:\\s*\"([^\"]*)\"");
      return std::regex_search(procedures_json, m, re) ? m[1].str() : std::string();
    }();
    stream::ProcedureSettings s = settings;
    s.keyframe_stride = recorded_setting(call, "keyframe_stride", cfg.keyframe_stride);
    s.refresh = recorded_setting(call, "refresh", cfg.refresh);
    s.window = recorded_setting(call, "window_size", cfg.window_size);
    s.dense_outputs = io.has(proc + "/depth");
    auto out = stream::run_procedure(ctx, weights, proc, images, S, H, W, s);
    for (const auto& [name, got] : out) {
      const std::string key = proc + "/" + name;
      if (!io.has(key)) continue;
      auto e = eval::compare_within(got, io.to_f32(key));
      bool ok = e.ok();
      all_ok = all_ok && ok;
      // NaN compares false, so it counts as over the bound.
      const bool over_max = max_error > 0 && !(e.max_rel_err <= max_error);
      within_max = within_max && !over_max;
      std::printf("%-40s %12.3g %12.3g  %s\n", key.c_str(), e.max_abs_err, e.max_rel_err,
                  over_max ? "FAIL (over --max-error)" : ok ? "ok" : (f16 ? "above" : "FAIL"));
      if (args.has("--dump")) {
        std::vector<int64_t> dims = io.tensor(key).shape;
        dump.add(key, weights::DType::F32, dims, got.data(), got.size() * 4);
      }
    }
  }
  if (!any) throw std::runtime_error(args.get("--io") + ": no procedure outputs (full/, batch_refresh/, stream_causal/, stream_window/)");
  if (args.has("--dump")) dump.write(args.get("--dump"), false);
  if (f16) {
    std::string what;
    auto add = [&](const char* part) { what += (what.empty() ? "" : ", ") + std::string(part); };
    if (choice.weights_dtype == graph::DType::F16) add("f16 weights");
    if (int8_weights) add("int8 weights");
    if (choice.kv_dtype == graph::DType::F16) add("f16 K/V caches");
    if (int8_kv) add("int8 K/V caches");
    if (f16_gemm) add("f16 GEMM inputs (cooperative matrices)");
    if (f16_attention) add("f16 flash attention");
    if (!within_max) {
      std::printf("FAIL with %s: an output is over --max-error %g\n", what.c_str(), max_error);
      return 1;
    }
    std::printf("%s with %s (errors reported against the f32 tolerance%s)\n", all_ok ? "PASS" : "OUTSIDE",
                what.c_str(), max_error > 0 ? ", all within --max-error" : "; not a failure");
    return 0;
  }
  all_ok = all_ok && within_max;
  std::printf("%s\n", all_ok ? "PASS" : "FAIL");
  return all_ok ? 0 : 1;
}

CommandRegistration registration("verify", "check the engine against a golden IO file", run_verify);

}  // namespace
}  // namespace longstream::cli
