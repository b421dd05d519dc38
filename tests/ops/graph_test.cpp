// The graph layer itself: memory planning by lifetime, record once / replay with new
// inputs, per-run params, barriers only where there is a hazard.
#include "graph/memory_plan.hpp"
#include "graph/ops/elementwise.hpp"
#include "tests/ops/op_harness.hpp"

namespace longstream::testing {
namespace {

using graph::Shape;
namespace ops = graph::ops;

TEST_F(DeviceTest, PlannerReusesMemoryOfDeadTensors) {
  graph::Graph g(ctx().device());
  auto x = g.input("x", Shape{1024});
  auto a = ops::add(g, x, x);  // a dies after b
  auto b = ops::add(g, a, a);
  auto c = ops::add(g, b, b);  // may reuse a's memory
  auto d = ops::add(g, c, c);
  g.output(d, "d");
  auto plan = graph::plan_memory(g);
  EXPECT_EQ(plan.naive_bytes, 4u * 4096);
  EXPECT_LE(plan.total_bytes, 3u * 4096);  // c reuses a; d (output) lives to the end
  EXPECT_NE(plan.offsets[b.storage], plan.offsets[a.storage]);
  EXPECT_NE(plan.offsets[c.storage], plan.offsets[b.storage]);
  EXPECT_EQ(plan.offsets[x.storage], graph::MemoryPlan::kUnplaced);
}

// A dispatch's push constants must be its shader's block with every address slot set.
TEST_F(DeviceTest, NodesWithUnsetOrMismatchedPushConstantsAreRefused) {
  graph::Graph g(ctx().device());
  auto x = g.input("x", Shape{16});
  using S = shaders::binary;
  graph::Node unset;
  unset.label = "unset";
  unset.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 64});
  unset.set_push(S::Push{.a = unset.address(x), .b = unset.address(x), .n = 16, .nb = 16});  // c missing
  EXPECT_THROW(g.add(unset), std::logic_error);
  graph::Node other;
  other.label = "other";
  other.pipeline = vk::pipeline_key<S>({}, {.workgroup_size = 64});
  other.set_push(shaders::mean_rows::Push{.x = other.address(x), .y = other.address(x), .rows = 1, .cols = 16, .ld = 16});
  EXPECT_THROW(g.add(other), std::logic_error);
  graph::Node ok = unset;
  auto push = S::Push{.a = ok.address(x), .b = ok.address(x), .c = ok.address(x), .n = 16, .nb = 16};
  ok.set_push(push);
  EXPECT_NO_THROW(g.add(ok));
}

TEST_F(DeviceTest, RecordedOnceReplayedWithNewInputs) {
  graph::Graph g(ctx().device());
  auto x = g.input("x", Shape{5, 3});
  auto y = g.input("y", Shape{3});
  auto s = ops::add(g, x, y);
  auto p = ops::mul(g, s, s);
  g.output(p, "p");
  graph::CompiledGraph compiled(ctx(), std::move(g));
  EXPECT_EQ(compiled.dispatch_count(), 2u);
  for (int run = 0; run < 3; ++run) {
    auto xv = random_values(15, 10 + run), yv = random_values(3, 20 + run);
    compiled.set_input(x, xv);
    compiled.set_input(y, yv);
    compiled.run();
    auto out = compiled.read("p");
    for (size_t i = 0; i < 15; ++i) {
      float v = xv[i] + yv[i % 3];
      EXPECT_EQ(out[i], v * v);
    }
  }
}

TEST_F(DeviceTest, IndependentOpsShareABarrier) {
  graph::Graph g(ctx().device());
  auto x = g.input("x", Shape{64});
  auto a = ops::add(g, x, x);
  auto b = ops::mul(g, x, x);  // independent of a: no barrier between them
  auto c = ops::add(g, a, b);  // depends on both: one barrier
  g.output(c, "c");
  graph::CompiledGraph compiled(ctx(), std::move(g));
  EXPECT_EQ(compiled.barrier_count(), 2u);  // after the input upload, before c
}

TEST_F(DeviceTest, TimestampsGiveOneTimingPerOp) {
  graph::Graph g(ctx().device());
  auto x = g.input("x", Shape{4096});
  auto a = ops::add(g, x, x);
  g.output(ops::mul(g, a, x), "out");
  graph::CompiledGraph compiled(ctx(), std::move(g), {.timestamps = true});
  compiled.set_input(x, random_values(4096, 1));
  compiled.run();
  ASSERT_EQ(compiled.timings().size(), 2u);
  EXPECT_EQ(compiled.timings()[0].label, "add");
  EXPECT_EQ(compiled.timings()[1].label, "mul");
  EXPECT_GE(compiled.last_gpu_ms(), 0.0);
}

// A graph whose pipelines are made in the background records at its first run and gives
// what a graph compiled at once gives; destroyed before it ever ran, it leaves the
// library's workers to finish on their own.
TEST_F(DeviceTest, BackgroundPipelinesRecordAtTheFirstRun) {
  auto build = [&](bool background) {
    graph::Graph g(ctx().device());
    auto x = g.input("x", Shape{300});
    auto a = ops::add(g, x, x);
    g.output(ops::mul(g, a, x), "out");
    return std::make_unique<graph::CompiledGraph>(ctx(), std::move(g),
                                                  graph::ExecutorOptions{.pipelines_in_background = background});
  };
  auto at_once = build(false), later = build(true);
  const auto xv = random_values(300, 5);
  for (auto* c : {at_once.get(), later.get()}) {
    c->set_input(c->graph().inputs().at(0).second, xv);
    c->run();
  }
  EXPECT_EQ(later->read("out"), at_once->read("out"));
  EXPECT_EQ(later->barrier_count(), at_once->barrier_count());
  build(true).reset();
}

}  // namespace
}  // namespace longstream::testing
