// Parallel and background pipeline creation (PipelineLibrary::prepare and
// prepare_in_background, runtime/jit_warmup.hpp): every key is made once whoever asks, a
// failed key is reported by get() as before, and a library destroyed while its workers
// still run is clean (the fixture fails a test on any validation message).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <set>
#include <thread>
#include <vector>

#include "runtime/jit_warmup.hpp"
#include "runtime/pipeline.hpp"
#include "runtime/task_pool.hpp"
#include "runtime/vk_error.hpp"
#include "tests/support/device_fixture.hpp"

namespace longstream::vk {
namespace {

using testing::DeviceTest;

// Small, quickly compiled variants: binary's operations at a few workgroup sizes.
std::vector<PipelineKey> binary_keys(uint32_t sizes) {
  std::vector<PipelineKey> keys;
  for (uint32_t wg = 1; wg <= sizes; ++wg)
    for (uint32_t op = 0; op < 3; ++op)
      keys.push_back(pipeline_key<shaders::binary>({}, {.workgroup_size = 32 * wg, .OP = op}));
  return keys;
}

TEST(TaskPool, RunsEveryTaskOnItsWorkersAndDropsQueuedOnesWhenDestroyed) {
  std::atomic<int> done{0};
  std::atomic<bool> bad_worker{false};
  {
    TaskPool pool(3);
    EXPECT_EQ(pool.size(), 3u);
    for (int i = 0; i < 50; ++i)
      pool.submit([&](size_t worker) {
        if (worker >= 3) bad_worker = true;
        ++done;
      });
    while (done < 50) std::this_thread::yield();
  }
  EXPECT_EQ(done, 50);
  EXPECT_FALSE(bad_worker);
  std::atomic<int> started{0};
  {
    TaskPool pool(1);
    for (int i = 0; i < 20; ++i)
      pool.submit([&](size_t) {
        ++started;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      });
  }  // the one running finishes, the rest are dropped
  EXPECT_LT(started, 20);
}

// Four threads prepare and get the same keys at once: one pipeline per key, and every
// thread gets the same handle for it; a serially filled library has the same keys.
TEST_F(DeviceTest, ConcurrentPreparesMakeEachKeyOnceAsSerialCreationDoes) {
  const auto keys = binary_keys(6);
  PipelineLibrary parallel(ctx().device());
  std::vector<std::vector<VkPipeline>> seen(4);
  std::vector<std::thread> callers;
  for (size_t t = 0; t < seen.size(); ++t)
    callers.emplace_back([&, t] {
      parallel.prepare(keys);
      for (const auto& k : keys) seen[t].push_back(parallel.get(k));
    });
  for (auto& c : callers) c.join();
  EXPECT_EQ(parallel.size(), keys.size());
  for (size_t t = 1; t < seen.size(); ++t) EXPECT_EQ(seen[t], seen[0]);
  EXPECT_EQ(std::set<VkPipeline>(seen[0].begin(), seen[0].end()).size(), keys.size());
  EXPECT_EQ(std::count(seen[0].begin(), seen[0].end(), VK_NULL_HANDLE), 0);

  PipelineLibrary serial(ctx().device());
  for (const auto& k : keys) EXPECT_NE(serial.get(k), VK_NULL_HANDLE);
  EXPECT_EQ(serial.size(), parallel.size());
}

// prepare never throws for a key; get() reports the failure as it did before.
TEST_F(DeviceTest, APreparedKeyThatFailsIsReportedByGet) {
  PipelineLibrary library(ctx().device());
  const PipelineKey malformed{shaders::binary::id(), {64, 0, 7}};
  const PipelineKey good = pipeline_key<shaders::binary>({}, {.workgroup_size = 64, .OP = 1});
  EXPECT_NO_THROW(library.prepare({malformed, good}));
  EXPECT_EQ(library.size(), 1u);
  EXPECT_THROW(library.get(malformed), std::logic_error);
  EXPECT_NE(library.get(good), VK_NULL_HANDLE);
}

// Background creation: get() waits for a key a worker is making; a library destroyed
// while its workers still have keys queued or running drops them and is clean.
TEST_F(DeviceTest, BackgroundCreationIsWaitedForAndSafeToAbandon) {
  const auto keys = binary_keys(8);
  {
    PipelineLibrary library(ctx().device());
    library.prepare_in_background(keys);
    EXPECT_NE(library.get(keys.back()), VK_NULL_HANDLE);
    library.prepare(keys);
    EXPECT_EQ(library.size(), keys.size());
  }
  for (int round = 0; round < 3; ++round) {
    PipelineLibrary library(ctx().device());
    library.prepare_in_background(keys);
  }
}

// On llvmpipe the workers compile on their own devices (unless switched off), elsewhere
// creation alone is the work.
TEST_F(DeviceTest, WarmUpDevicesOnlyForADriverThatCompilesAtFirstDispatch) {
  const DeviceCaps& caps = ctx().device().caps();
  PipelineLibrary library(ctx().device());
  EXPECT_EQ(library.warms_up(), jit_warmup_helps(caps));
  if (caps.driver_id != VK_DRIVER_ID_MESA_LLVMPIPE) {
    EXPECT_FALSE(library.warms_up());
  }
  EXPECT_GE(library.threads(), 1u);
  JitWarmup warmup(ctx().device());
  EXPECT_NO_THROW(warmup.compile(pipeline_key<shaders::binary>({}, {.workgroup_size = 64, .OP = 2})));
  // A kernel reading through texel views gets the warm-up's texel set (validation checks it).
  EXPECT_NO_THROW(
      warmup.compile(pipeline_key<shaders::load_probe>({.noint64 = true, .texel = true}, {.workgroup_size = 64})));
  EXPECT_THROW(warmup.compile({shaders::binary::id(), {64, 0, 7}}), std::logic_error);
}

}  // namespace
}  // namespace longstream::vk
