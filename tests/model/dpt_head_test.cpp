// The DPT heads on the device from the golden frame-0 aggregator taps of the tiny case:
// every depth-head stage of the trace, both preactivations and the activated, scaled
// outputs of full/ frame 0 (README section 10 tolerance), fused and traced builds, frame
// batching, f16 weights (reported), bad input.
#include <cmath>
#include <cstdio>

#include "engine/model/dpt_head.hpp"
#include "engine/weights/weight_set.hpp"
#include "graph/executor.hpp"
#include "tests/ops/layout.hpp"
#include "tests/support/compare.hpp"
#include "tests/support/device_fixture.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
using graph::Tensor;

std::vector<float> io_tensor(const std::string& name) { return golden_file("tiny_io.safetensors").to_f32(name); }

std::vector<float> first(const std::vector<float>& v, size_t count) {
  return std::vector<float>(v.begin(), v.begin() + long(count));
}

// The four tapped aggregator layers of golden frame 0, [P, 2C] each.
std::vector<std::vector<float>> golden_taps(const weights::ModelConfig& cfg) {
  std::vector<std::vector<float>> taps;
  for (int layer : cfg.dpt_layers) {
    char name[64];
    std::snprintf(name, sizeof name, "trace/aggregator_layer%02d_out", layer);
    taps.push_back(io_tensor(name));
  }
  return taps;
}

struct HeadResult {
  std::map<std::string, std::vector<float>> values;  // values, conf, preactivation, trace/<stage>
  std::map<std::string, Shape> shapes;
  size_t dispatches = 0;
};

// Builds the named heads over `frames` frames (per-frame taps), runs once, reads back.
std::map<std::string, HeadResult> run_heads(const model::DeviceWeights& weights, const std::vector<std::string>& heads,
                                            const std::vector<std::vector<std::vector<float>>>& frame_taps, float scale,
                                            bool trace) {
  const auto& cfg = weights.config();
  auto& ctx = shared_context();
  const int64_t S = int64_t(frame_taps.size()), P = cfg.tokens_per_frame(), D = 2 * int64_t{cfg.embed_dim};
  graph::Graph g(ctx.device());
  model::GraphBuilder b(ctx, g, weights);
  model::DptInput in;
  std::vector<std::pair<Tensor, std::vector<float>>> inputs;
  for (size_t k = 0; k < cfg.dpt_layers.size(); ++k) {
    Tensor t = g.input("tap" + std::to_string(k), Shape{S * P, D});
    std::vector<float> v;
    for (const auto& taps : frame_taps) v.insert(v.end(), taps[k].begin(), taps[k].end());
    inputs.emplace_back(t, std::move(v));
    in.taps.push_back(t);
  }
  in.scale = g.input("scale", Shape{1});
  inputs.emplace_back(in.scale, std::vector<float>{scale});
  in.frames = S;
  in.tokens_per_frame = P;
  in.patch_start = cfg.patch_start_idx();
  in.patch_h = cfg.patch_grid_h();
  in.patch_w = cfg.patch_grid_w();
  in.image_h = cfg.image_height;
  in.image_w = cfg.image_width;
  in.trace = trace;
  model::DptPosTables shared;
  std::map<std::string, std::map<std::string, Tensor>> outputs;
  for (const auto& head : heads) {
    model::DptOutput out = model::build_dpt_head(b, head, in, &shared);
    auto& o = outputs[head];
    o["values"] = out.values;
    o["conf"] = out.conf;
    o["preactivation"] = out.preactivation;
    o["preactivation_frame0"] = out.preactivation_frame0;
    for (const auto& [stage, t] : out.trace_frame0) o["trace/" + stage] = t;
  }
  for (const auto& [head, o] : outputs)
    for (const auto& [name, t] : o) g.output(t, head + "/" + name);
  auto tables = std::move(b.tables());
  graph::CompiledGraph compiled(ctx, std::move(g));
  for (const auto& [t, v] : inputs) compiled.set_input(t, v);
  compiled.run();
  std::map<std::string, HeadResult> result;
  for (const auto& [head, o] : outputs) {
    HeadResult& r = result[head];
    for (const auto& [name, t] : o) {
      r.values[name] = compiled.read(t);
      r.shapes[name] = t.shape;
    }
    r.dispatches = compiled.dispatch_count();
  }
  return result;
}

struct Errors {
  double worst_rel = 0;
  std::string worst_name;
  void add(const std::string& name, const CompareResult& c) {
    if (c.max_rel_err > worst_rel) {
      worst_rel = c.max_rel_err;
      worst_name = name;
    }
  }
};

// Compares and prints; `enforce` holds it to the golden tolerance.
CompareResult check(const std::string& label, const std::vector<float>& got, const std::vector<float>& ref, bool enforce,
                    Errors* errors = nullptr) {
  EXPECT_EQ(got.size(), ref.size()) << label;
  const CompareResult c = compare(got, ref);
  std::printf("  %-40s max abs %.3g  max abs / max|ref| %.3g\n", label.c_str(), c.max_abs_err, c.max_rel_err);
  if (enforce) {
    EXPECT_TRUE(c.ok()) << c.describe(label);
  }
  for (float v : got) {
    if (!std::isfinite(v)) {
      ADD_FAILURE() << label << ": non-finite output";
      break;
    }
  }
  if (errors) errors->add(label, c);
  return c;
}

// Device HWC [h, w, C] against a golden CHW trace.
void check_map(const std::string& label, const HeadResult& r, const std::string& name, const std::vector<float>& ref_chw,
               bool enforce, Errors* errors = nullptr) {
  const Shape s = r.shapes.at(name);
  ASSERT_EQ(s.rank, 3) << name;
  check(label, hwc_to_chw(r.values.at(name), s[2], s[0], s[1]), ref_chw, enforce, errors);
}

const char* const kDepthStages[] = {
    "project0_out",  "resize0_in",    "resize0_out",    "project1_out",     "resize1_in",     "resize1_out",
    "project2_out",  "resize2_in",    "resize2_out",    "project3_out",     "resize3_in",     "resize3_out",
    "layer1_rn_out", "layer2_rn_out", "layer3_rn_out",  "layer4_rn_out",    "refinenet4_out", "refinenet3_out",
    "refinenet2_out", "refinenet1_out", "output_conv1_out", "output_conv2_in"};

// Activated frame-0 outputs against full/ (depth and points are x scale, spec §8).
void check_outputs(const std::string& head, const HeadResult& r, size_t frame, bool enforce, Errors* errors = nullptr) {
  const size_t plane = 56 * 70;
  const auto& values = r.values.at("values");
  const auto& conf = r.values.at("conf");
  const std::string value_name = head == "depth_head" ? "full/depth" : "full/world_points";
  const std::string conf_name = head == "depth_head" ? "full/depth_conf" : "full/world_points_conf";
  const size_t channels = head == "depth_head" ? 1 : 3;
  const auto ref_values = first(io_tensor(value_name), plane * channels);
  const auto ref_conf = first(io_tensor(conf_name), plane);
  check(value_name + " frame 0", std::vector<float>(values.begin() + long(frame * plane * channels),
                                                    values.begin() + long((frame + 1) * plane * channels)),
        ref_values, enforce, errors);
  check(conf_name + " frame 0",
        std::vector<float>(conf.begin() + long(frame * plane), conf.begin() + long((frame + 1) * plane)), ref_conf,
        enforce, errors);
}

class DptHeadTest : public DeviceTest {
 protected:
  static void SetUpTestSuite() {
    const auto& file = golden_file("tiny_weights.safetensors");
    auto set = weights::WeightSet::bind(file);
    f32_ = std::make_unique<model::DeviceWeights>(shared_context(), set, graph::DType::F32);
    if (shared_context().device().fp16_unavailable().empty())  // else the f16 test skips
      f16_ = std::make_unique<model::DeviceWeights>(shared_context(), set, graph::DType::F16);
  }
  static void TearDownTestSuite() {
    f32_.reset();
    f16_.reset();
  }
  static float golden_scale() { return io_tensor("full/predicted_scale_factor")[0]; }
  static std::unique_ptr<model::DeviceWeights> f32_, f16_;
};
std::unique_ptr<model::DeviceWeights> DptHeadTest::f32_;
std::unique_ptr<model::DeviceWeights> DptHeadTest::f16_;

TEST_F(DptHeadTest, TracedDepthHeadMatchesEveryGoldenStage) {
  auto taps = golden_taps(f32_->config());
  auto result = run_heads(*f32_, {"depth_head"}, {taps}, golden_scale(), /*trace=*/true);
  const HeadResult& r = result.at("depth_head");
  for (const char* stage : kDepthStages) {
    ASSERT_TRUE(r.values.count(std::string("trace/") + stage)) << "stage " << stage << " not traced";
    check_map(std::string("depth_head/") + stage, r, std::string("trace/") + stage,
              io_tensor(std::string("trace/depth_head/") + stage), true);
  }
  check_map("depth_head/preactivation", r, "preactivation_frame0", io_tensor("trace/depth_head/preactivation"), true);
  check_outputs("depth_head", r, 0, true);
}

TEST_F(DptHeadTest, FusedHeadsMatchPreactivationsAndFullOutputs) {
  auto taps = golden_taps(f32_->config());
  auto result = run_heads(*f32_, {"depth_head", "point_head"}, {taps}, golden_scale(), /*trace=*/false);
  for (const char* head : {"depth_head", "point_head"}) {
    const HeadResult& r = result.at(head);
    EXPECT_TRUE(r.values.count("trace/resize0_in") == 0) << "the fused build traces nothing";
    check_map(std::string(head) + "/preactivation", r, "preactivation_frame0",
              io_tensor(std::string("trace/") + head + "/preactivation"), true);
    check_outputs(head, r, 0, true);
  }
  EXPECT_EQ(result.at("depth_head").shapes.at("values"), (Shape{1, 56, 70, 1}));
  EXPECT_EQ(result.at("point_head").shapes.at("values"), (Shape{1, 56, 70, 3}));
  EXPECT_EQ(result.at("point_head").shapes.at("conf"), (Shape{1, 56, 70}));
}

TEST_F(DptHeadTest, FramesAreIndependentInABatch) {
  // Frame 1 is a perturbed copy of frame 0; the two-frame call must reproduce the golden
  // frame 0 and, for frame 1, a one-frame call on the perturbed taps.
  auto taps = golden_taps(f32_->config());
  auto other = taps;
  for (size_t k = 0; k < other.size(); ++k) {
    auto noise = random_values(other[k].size(), uint32_t(11 + k), 0.3f);
    for (size_t i = 0; i < other[k].size(); ++i) other[k][i] = 0.8f * other[k][i] + noise[i];
  }
  const float scale = golden_scale();
  for (bool trace : {false, true}) {
    auto pair = run_heads(*f32_, {"depth_head", "point_head"}, {taps, other}, scale, trace);
    auto alone = run_heads(*f32_, {"depth_head", "point_head"}, {other}, scale, false);
    for (const char* head : {"depth_head", "point_head"}) {
      const HeadResult& r = pair.at(head);
      check_outputs(head, r, 0, true);
      const auto& a = alone.at(head).values;
      for (const char* name : {"values", "conf", "preactivation"}) {
        const auto& both = r.values.at(name);
        ASSERT_EQ(both.size(), 2 * a.at(name).size()) << name;
        const std::vector<float> frame1(both.begin() + long(a.at(name).size()), both.end());
        check(std::string(head) + " frame 1 " + name + (trace ? " (traced)" : ""), frame1, a.at(name), true);
      }
    }
    if (trace)
      check_map("depth_head/refinenet1_out (2 frames)", pair.at("depth_head"), "trace/refinenet1_out",
                io_tensor("trace/depth_head/refinenet1_out"), true);
  }
}

TEST_F(DptHeadTest, DispatchCountPerFrame) {
  auto taps = golden_taps(f32_->config());
  const float scale = golden_scale();
  std::vector<size_t> counts;
  for (size_t frames = 1; frames <= 4; ++frames)
    counts.push_back(run_heads(*f32_, {"depth_head"}, std::vector(frames, taps), scale, false).at("depth_head").dispatches);
  std::printf("  dispatches of one head: 1 frame %zu, 2 frames %zu, 3 frames %zu, 4 frames %zu (per extra frame %zu)\n",
              counts[0], counts[1], counts[2], counts[3], counts[3] - counts[2]);
  // Linear in the frames beyond the first (one frame fuses the PE adds into the projections).
  EXPECT_EQ(counts[3] - counts[2], counts[2] - counts[1]);
  EXPECT_LT(counts[0], counts[1]);
  const size_t per_frame = counts[2] - counts[1];
  EXPECT_GT(counts[1], 2 * per_frame) << "a shared part (norms, projections, last conv, activation) runs once";
}

TEST_F(DptHeadTest, F16WeightsErrorReport) {
  LONGSTREAM_SKIP_WITHOUT_F16(ctx());
  // f16 matrices are measured against the golden data, not held to the float32 bound; the
  // sanity bound only catches a broken f16 path.
  auto taps = golden_taps(f16_->config());
  auto result = run_heads(*f16_, {"depth_head", "point_head"}, {taps}, golden_scale(), /*trace=*/true);
  Errors errors;
  std::printf("  f16 weights:\n");
  const HeadResult& r = result.at("depth_head");
  for (const char* stage : kDepthStages)
    check_map(std::string("f16 depth_head/") + stage, r, std::string("trace/") + stage,
              io_tensor(std::string("trace/depth_head/") + stage), false, &errors);
  for (const char* head : {"depth_head", "point_head"}) {
    check_map(std::string("f16 ") + head + "/preactivation", result.at(head), "preactivation_frame0",
              io_tensor(std::string("trace/") + head + "/preactivation"), false, &errors);
    check_outputs(head, result.at(head), 0, false, &errors);
  }
  std::printf("  f16 worst: %s, max abs / max|ref| %.3g\n", errors.worst_name.c_str(), errors.worst_rel);
  EXPECT_LT(errors.worst_rel, 2e-2) << errors.worst_name;
}

TEST_F(DptHeadTest, BadInputIsRejectedWithAMessage) {
  const auto& cfg = f32_->config();
  auto& ctx = shared_context();
  graph::Graph g(ctx.device());
  model::GraphBuilder b(ctx, g, *f32_);
  model::DptInput in;
  in.frames = 1;
  in.tokens_per_frame = cfg.tokens_per_frame();
  in.patch_start = cfg.patch_start_idx();
  in.patch_h = cfg.patch_grid_h();
  in.patch_w = cfg.patch_grid_w();
  in.image_h = cfg.image_height;
  in.image_w = cfg.image_width;
  const int64_t D = 2 * int64_t{cfg.embed_dim};
  for (const char* name : {"t0", "t1", "t2"}) in.taps.push_back(g.input(name, Shape{in.tokens_per_frame, D}));
  auto expect_message = [&](const model::DptInput& bad, const std::string& head, const std::string& part) {
    try {
      model::build_dpt_head(b, head, bad);
      ADD_FAILURE() << "accepted bad input (" << part << ")";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  expect_message(in, "depth_head", "taps");
  in.taps.push_back(g.input("t3", Shape{in.tokens_per_frame, D + 4}));
  expect_message(in, "depth_head", "[frames * P, 2C]");
  in.taps[3] = g.input("t3b", Shape{in.tokens_per_frame, D});
  expect_message(in, "sky_head", "unknown head");
  model::DptInput wrong_size = in;
  wrong_size.image_w += 1;
  expect_message(wrong_size, "depth_head", "patch grid");
  model::DptInput wrong_tokens = in;
  wrong_tokens.patch_start = 7;
  expect_message(wrong_tokens, "point_head", "do not fit");
}

}  // namespace
}  // namespace longstream::testing
