// `longstream devices --json`, what the device check reads: the selected device, its
// capabilities, the policy and, for every kernel override value, whether it can run it.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace longstream::testing {
namespace {

TEST(DevicesCommand, JsonListsCapabilitiesPolicyAndKernelChoices) {
  const std::string dir = temp_dir("devices_json");
  auto r = run_longstream("devices --json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_FALSE(j["devices"].empty());
  const nlohmann::json* selected = nullptr;
  for (const auto& d : j["devices"])
    if (d["index"] == j["selected"]) selected = &d;
  ASSERT_NE(selected, nullptr);
  const auto& d = *selected;
  for (const char* key : {"name", "type", "driver_name", "api_version", "subgroup", "shader_float16", "cooperative_matrix"})
    EXPECT_TRUE(d.contains(key)) << key;
  EXPECT_TRUE(d["cooperative_matrix"]["shapes"].is_array());
  EXPECT_GT(int(d["subgroup"]["size"]), 0);
  // Every key of the kernel policy, its default among the choices the device can run.
  for (const char* key : {"gemm", "attention", "norm", "subgroups", "f16", "coopmat", "fuse-qkv", "fuse-ln"}) {
    ASSERT_TRUE(d["kernels"].contains(key)) << key;
    const std::string chosen = d["kernels"][key];
    ASSERT_TRUE(d["kernel_choices"][key].contains(chosen)) << key << "=" << chosen;
    EXPECT_EQ(d["kernel_choices"][key][chosen], "ok") << key << "=" << chosen;
  }
  // A CPU device's start-up load timing, and the default GEMM it chose (runtime/load_timing.hpp).
  ASSERT_TRUE(d.contains("gemm_load_probe"));
  if (d["type"] == "CPU") {
    EXPECT_FALSE(std::string(d["gemm_load_probe"]["detail"]).empty());
    const std::string expected = d["gemm_load_probe"]["texel_faster"] ? "regblock-texel" : "regblock";
    if (d["kernels"]["gemm"] != "regblock-nosubgroups") {
      EXPECT_EQ(d["kernels"]["gemm"], expected);
    }
  }
  // The real cooperative-matrix kernels only behind the extension and its self-test; the
  // emulated ones wherever f16 and pinned shuffles are (lavapipe: yes).
  const auto& cm = d["cooperative_matrix"];
  for (const char* key : {"nv", "khr", "khr_kernels_built", "vulkan_memory_model", "api", "fragment_shape", "self_test", "apis"})
    EXPECT_TRUE(cm.contains(key)) << key;
  // Per extension: its usable shapes, self-test, timing and why it is not used.
  for (const char* api : {"khr", "nv"}) {
    ASSERT_TRUE(cm["apis"].contains(api)) << api;
    for (const char* key : {"usable_shapes", "enabled", "self_test", "passed_shapes", "faster_than_tiled", "timing", "problem"})
      EXPECT_TRUE(cm["apis"][api].contains(key)) << api << "." << key;
    EXPECT_EQ(d["kernel_choices"]["coopmat"][api] == "ok", cm["apis"][api]["problem"] == "") << api;
  }
  if (!cm["nv"] && !cm["khr"]) {
    EXPECT_NE(d["kernel_choices"]["coopmat"]["on"], "ok");
    EXPECT_NE(std::string(d["kernel_choices"]["gemm"]["coopmat"]).find("lacks VK_KHR_cooperative_matrix and VK_NV_cooperative_matrix"),
              std::string::npos);
    EXPECT_NE(std::string(d["kernel_choices"]["coopmat"]["khr"]).find("lacks VK_KHR_cooperative_matrix"), std::string::npos);
    EXPECT_EQ(cm["self_test"]["state"], "not run");
    EXPECT_EQ(cm["api"], "off");
  }
  EXPECT_EQ(d["kernel_choices"]["coopmat"]["on"] == "ok", cm["self_test"]["state"] == "passed");
  if (d["shader_float16"] && d["subgroup"]["shuffle"] && d["subgroup"]["size_control"]) {
    EXPECT_EQ(d["kernel_choices"]["gemm"]["coopmat-emulated"], "ok");
  }

  // Overrides the device cannot run leave no policy, and say why.
  auto off = run_longstream("devices --json --kernels coopmat=on", dir);
  ASSERT_EQ(off.code, 0) << off.err;
  const auto k = nlohmann::json::parse(off.out);
  EXPECT_TRUE(k["devices"][0]["kernels"].is_null());
  EXPECT_NE(std::string(k["devices"][0]["kernels_error"]).find("coopmat"), std::string::npos);
}

}  // namespace
}  // namespace longstream::testing
