// longstream devices: every Vulkan device with its type, driver, memory heaps, the
// limits the engine depends on and the kernel policy it would get, and which one would
// be chosen.
#include <iostream>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/options/args.hpp"
#include "cli/command_registry.hpp"
#include "runtime/cooperative_matrix.hpp"
#include "runtime/device_catalog.hpp"
#include "runtime/instance.hpp"
#include "runtime/kernel_policy.hpp"

namespace longstream::cli {
namespace {

std::string version_text(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

const char* self_test_state(vk::FragmentSelfTestState s) {
  switch (s) {
    case vk::FragmentSelfTestState::Passed: return "passed";
    case vk::FragmentSelfTestState::Failed: return "failed";
    case vk::FragmentSelfTestState::NotRun: break;
  }
  return "not run";
}

nlohmann::ordered_json shape_json(const vk::FragmentShape& f) { return {{"m", f.m}, {"n", f.n}, {"k", f.k}}; }
nlohmann::ordered_json shape_list(const std::vector<vk::FragmentShape>& shapes) {
  nlohmann::ordered_json out = nlohmann::ordered_json::array();
  for (const auto& f : shapes) out.push_back(shape_json(f));
  return out;
}

// One device for --json: identity, the capabilities the kernel choice reads, the policy it
// would get, and for every kernel override whether it can run it ("ok" or why not).
nlohmann::ordered_json device_json(const vk::DeviceCaps& d, const vk::KernelOverrides& overrides) {
  nlohmann::ordered_json j;
  j["index"] = d.index;
  j["name"] = d.name;
  j["type"] = d.type_name();
  j["vendor_id"] = d.vendor_id;
  j["device_id"] = d.device_id;
  j["driver_name"] = d.driver_name;
  j["driver_info"] = d.driver_info;
  j["api_version"] = version_text(d.api_version);
  j["device_local_bytes"] = d.device_local_bytes();
  j["max_shared_memory"] = d.max_shared_memory;
  j["subgroup"] = {{"size", d.subgroup_size}, {"min", d.min_subgroup_size}, {"max", d.max_subgroup_size},
                   {"size_control", d.subgroup_size_control}, {"compute", d.subgroup_in_compute},
                   {"arithmetic", (d.subgroup_ops & VK_SUBGROUP_FEATURE_ARITHMETIC_BIT) != 0},
                   {"shuffle", (d.subgroup_ops & VK_SUBGROUP_FEATURE_SHUFFLE_BIT) != 0}};
  j["shader_float16"] = d.shader_float16;
  j["storage_buffer_16bit"] = d.storage_buffer_16bit;
  j["storage_buffer_8bit"] = d.storage_buffer_8bit;
  j["shader_int64"] = d.shader_int64;
  nlohmann::ordered_json shapes = nlohmann::ordered_json::array();
  for (const auto& s : d.cooperative_matrix_shapes)
    shapes.push_back({{"m", s.m}, {"n", s.n}, {"k", s.k}, {"a", s.a}, {"b", s.b}, {"c", s.c}, {"result", s.result},
                      {"scope", s.scope}, {"saturating", s.saturating}, {"api", s.api}});
  // Per extension: the shapes the kernels may use, the self-test of each, the timing
  // against the tiled GEMM and whether its fragments may be used ("" when they may).
  nlohmann::ordered_json apis;
  for (vk::FragmentApi api : {vk::FragmentApi::Khr, vk::FragmentApi::Nv}) {
    const vk::FragmentApiState& f = d.fragments(api);
    apis[api == vk::FragmentApi::Khr ? "khr" : "nv"] = {
        {"usable_shapes", shape_list(vk::usable_fragment_shapes(d, api))},
        {"enabled", f.enabled},
        {"self_test", {{"state", self_test_state(f.self_test)}, {"detail", f.self_test_detail}}},
        {"passed_shapes", shape_list(f.passed)},
        {"faster_than_tiled", f.faster_than_tiled},
        {"timing", f.timing_detail},
        {"problem", vk::real_fragments_problem(d, api)}};
  }
  // The extension the default policy uses, and (as before) its shapes and self-test.
  const std::optional<vk::FragmentApi> used = vk::preferred_fragment_api(d);
  const vk::FragmentApi shown = used ? *used : d.khr_cooperative_matrix || !d.nv_cooperative_matrix ? vk::FragmentApi::Khr
                                                                                                     : vk::FragmentApi::Nv;
  const std::vector<vk::FragmentShape> shown_shapes =
      used ? d.fragments(*used).passed : vk::usable_fragment_shapes(d, shown);
  nlohmann::ordered_json fragment = nullptr;
  if (!shown_shapes.empty()) fragment = shape_json(shown_shapes.front());
  j["cooperative_matrix"] = {{"nv", d.nv_cooperative_matrix},
                             {"khr", d.khr_cooperative_matrix},
                             {"khr_kernels_built", vk::khr_kernels_built()},
                             {"vulkan_memory_model", d.vulkan_memory_model},
                             {"shapes", shapes},
                             {"api", used ? (*used == vk::FragmentApi::Khr ? "khr" : "nv") : "off"},
                             {"fragment_shape", fragment},
                             {"self_test", {{"state", self_test_state(d.fragments(shown).self_test)},
                                            {"detail", d.fragments(shown).self_test_detail}}},
                             {"apis", apis}};
  j["gemm_load_probe"] = {{"timed", d.texel_loads_timed},
                          {"texel_faster", d.texel_loads_faster},
                          {"detail", d.load_timing_detail}};
  j["timestamp_period_ns"] = d.timestamp_period_ns;
  try {
    for (const auto& [key, value] : vk::resolve_kernel_policy(d, overrides).fields()) j["kernels"][key] = value;
  } catch (const vk::KernelPolicyError& e) {
    j["kernels"] = nullptr;
    j["kernels_error"] = e.what();
  }
  for (const auto& [key, values] : vk::kernel_override_values())
    for (const auto& value : values) {
      try {
        vk::resolve_kernel_policy(d, overrides.then(vk::parse_kernel_overrides(key + "=" + value)));
        j["kernel_choices"][key][value] = "ok";
      } catch (const vk::KernelPolicyError& e) {
        j["kernel_choices"][key][value] = e.what();
      }
    }
  return j;
}

int run_devices(int argc, char** argv) {
  io::ArgParser parser("longstream devices", "List every Vulkan device with its type, driver, memory and limits.");
  parser.option("--device", "D", "mark the device an index or name substring selects (default: $LONGSTREAM_DEVICE or the best)")
      .option("--kernels", "KEY=VALUE,...", "show the policy with these overrides: " + vk::kernel_override_help())
      .flag("--json", "print the devices as JSON, with every kernel choice each can run (for scripts)");
  io::ParsedArgs args = parser.parse(argc, argv);
  vk::KernelOverrides overrides;
  try {
    overrides = vk::environment_kernel_overrides().then(vk::parse_kernel_overrides(args.get("--kernels")));
  } catch (const vk::KernelPolicyError& e) {
    throw io::UsageError(e.what(), parser.usage());
  }
  vk::Instance instance;
  const vk::DeviceCatalog catalog(instance, vk::SelfTest::Run);
  const auto& devices = catalog.devices();
  if (devices.empty()) {
    std::cerr << "longstream devices: no Vulkan devices found (Debian: apt-get install mesa-vulkan-drivers)\n";
    return 1;
  }
  const auto& chosen = catalog.select(args.get("--device"));
  if (args.has("--json")) {
    nlohmann::ordered_json out;
    out["selected"] = chosen.index;
    out["devices"] = nlohmann::ordered_json::array();
    for (const auto& d : devices) out["devices"].push_back(device_json(d, overrides));
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto& d : devices) {
    std::string policy;
    try {
      policy = vk::resolve_kernel_policy(d, overrides).describe();
    } catch (const vk::KernelPolicyError& e) {
      policy = std::string("unusable with these overrides: ") + e.what();
    }
    std::cout << d.describe() << "    kernels: " << policy << "\n" << (d.index == chosen.index ? "    -> selected\n" : "") << "\n";
  }
  return 0;
}

CommandRegistration registration("devices", "list Vulkan devices and their limits", run_devices);

}  // namespace
}  // namespace longstream::cli
