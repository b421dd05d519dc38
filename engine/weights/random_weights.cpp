#include "engine/weights/random_weights.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "engine/version.hpp"
#include "engine/weights/int8_weights.hpp"
#include "numeric/float16.hpp"

namespace longstream::weights {

namespace {

// Values are generated in independent blocks so large tensors can be filled by several
// threads with the same result.
constexpr size_t kBlock = 1 << 16;

uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9e3779b97f4a7c15ull);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

uint64_t fnv1a(const std::string& s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

double uniform01(uint64_t& state) {  // (0, 1)
  return (static_cast<double>(splitmix64(state) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

struct Distribution {
  enum Type { Normal, Uniform } type = Normal;
  double a = 0, b = 1;  // Normal: mean a, std b; Uniform: [a, b)
};

Distribution distribution_for(const WeightSpec& w) {
  switch (w.kind) {
    case WeightKind::Linear: return {Distribution::Normal, 0, 1 / std::sqrt(double(w.shape[1]))};
    case WeightKind::Conv: return {Distribution::Normal, 0, 1 / std::sqrt(double(w.shape[1] * w.shape[2] * w.shape[3]))};
    case WeightKind::ConvTranspose: return {Distribution::Normal, 0, 1 / std::sqrt(double(w.shape[0]))};
    case WeightKind::Bias: return {Distribution::Normal, 0, 0.02};
    case WeightKind::LayerNormWeight: return {Distribution::Normal, 1, 0.1};
    case WeightKind::LayerNormBias: return {Distribution::Normal, 0, 0.05};
    case WeightKind::LayerScale: return {Distribution::Uniform, 0.2, 0.5};
    case WeightKind::Token: return {Distribution::Normal, 0, 0.5};
  }
  return {};
}

void fill_block(const Distribution& d, uint64_t seed, size_t block, std::span<float> out) {
  uint64_t state = seed ^ (0xd1b54a32d192ed03ull * (block + 1));
  splitmix64(state);
  if (d.type == Distribution::Uniform) {
    for (float& v : out) v = static_cast<float>(d.a + (d.b - d.a) * uniform01(state));
    return;
  }
  for (size_t i = 0; i < out.size(); i += 2) {  // Box-Muller, two values per draw
    const double r = std::sqrt(-2.0 * std::log(uniform01(state)));
    const double t = 6.283185307179586 * uniform01(state);
    out[i] = static_cast<float>(d.a + d.b * r * std::cos(t));
    if (i + 1 < out.size()) out[i + 1] = static_cast<float>(d.a + d.b * r * std::sin(t));
  }
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Same conditioning as the golden weights: the final pose layer is damped and biased
// so that random poses have a forward-facing rotation and an unclipped field of view.
void condition_pose_output(const WeightSpec& w, std::span<float> out) {
  if (ends_with(w.name, "rel_pose_head.pose_branch.fc2.weight")) {
    const size_t cols = static_cast<size_t>(w.shape[1]);
    for (size_t i = 0; i < out.size(); ++i) out[i] *= (i / cols >= 7) ? 0.5f * 0.3f : 0.5f;
  } else if (ends_with(w.name, "rel_pose_head.pose_branch.fc2.bias") && out.size() >= 9) {
    out[6] += 0.5f;
    out[7] += 0.25f;
    out[8] += 0.25f;
  }
}

}  // namespace

RandomWeights::RandomWeights(const ModelConfig& config, uint64_t seed)
    : manifest_(weight_manifest(config)), seed_(seed) {}

const WeightSpec& RandomWeights::spec(const std::string& name) const {
  for (const auto& w : manifest_)
    if (w.name == name) return w;
  throw std::out_of_range("random weights: no tensor named '" + name + "' in the model");
}

void RandomWeights::fill(const WeightSpec& w, std::span<float> out) const {
  if (out.size() != static_cast<size_t>(w.numel()))
    throw std::invalid_argument("random weights: '" + w.name + "' has " + std::to_string(w.numel()) +
                                " elements, buffer holds " + std::to_string(out.size()));
  const Distribution d = distribution_for(w);
  const uint64_t seed = fnv1a(w.name) ^ (seed_ * 0x9e3779b97f4a7c15ull);
  const size_t blocks = (out.size() + kBlock - 1) / kBlock;
  auto run = [&](size_t first, size_t step) {
    for (size_t b = first; b < blocks; b += step)
      fill_block(d, seed, b, out.subspan(b * kBlock, std::min(kBlock, out.size() - b * kBlock)));
  };
  const size_t threads = std::min<size_t>(blocks, std::max(1u, std::thread::hardware_concurrency()));
  if (threads <= 1 || blocks < 8) {
    run(0, 1);
  } else {
    std::vector<std::thread> pool;
    for (size_t t = 0; t < threads; ++t) pool.emplace_back(run, t, threads);
    for (auto& th : pool) th.join();
  }
  condition_pose_output(w, out);
}

std::vector<float> RandomWeights::generate(const std::string& name) const {
  const WeightSpec& w = spec(name);
  std::vector<float> out(static_cast<size_t>(w.numel()));
  fill(w, out);
  return out;
}

RandomWeightsFile write_random_weights(const ModelConfig& config, uint64_t seed, DType dtype, const std::string& path,
                                       bool overwrite) {
  if (dtype != DType::F32 && dtype != DType::F16 && dtype != DType::I8)
    throw std::invalid_argument("random weights: the file dtype must be F32, F16 or I8");
  const RandomWeights random(config, seed);
  SafetensorsWriter writer;
  RandomWeightsFile report;
  for (const WeightSpec& w : random.manifest()) {
    report.tensors++;
    report.parameters += w.numel();
    if (dtype == DType::I8 && stored_as_int8(w)) {
      add_int8_weight(writer, w, [&random, &w](std::vector<float>& v) {
        v.resize(static_cast<size_t>(w.numel()));
        random.fill(w, v);
      });
      continue;
    }
    const DType stored = dtype == DType::I8 ? DType::F32 : dtype;  // int8 files keep the rest f32
    writer.add_deferred(w.name, stored, w.shape, [&random, &w, dtype = stored](uint8_t* dst, size_t nbytes) {
      const size_t n = static_cast<size_t>(w.numel());
      if (dtype == DType::F32) {  // generated in place: one buffer, the writer's
        if (nbytes != n * sizeof(float)) throw std::logic_error("random weights: buffer size mismatch");
        random.fill(w, std::span<float>(reinterpret_cast<float*>(dst), n));
        return;
      }
      std::vector<float> values(n);
      random.fill(w, values);
      auto* out = reinterpret_cast<uint16_t*>(dst);
      for (size_t i = 0; i < n; ++i) out[i] = numeric::float_to_half(values[i]);
    });
  }
  writer.set_metadata("config", config.to_json());
  writer.set_metadata("generator", std::string("longstream convert --random-weights ") + version());
  writer.set_metadata("random_weights_seed", std::to_string(seed));
  report.bytes = writer.data_bytes();
  writer.write(path, overwrite);
  return report;
}

}  // namespace longstream::weights
