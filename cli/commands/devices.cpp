// longstream devices: every Vulkan device with its type, driver, memory heaps, the
// limits the engine depends on and the kernel policy it would get, and which one would
// be chosen.
#include <iostream>

#include "cli/args.hpp"
#include "cli/command_registry.hpp"
#include "runtime/device_info.hpp"
#include "runtime/instance.hpp"
#include "runtime/kernel_policy.hpp"

namespace longstream::cli {
namespace {

int run_devices(int argc, char** argv) {
  ArgParser parser("longstream devices", "List every Vulkan device with its type, driver, memory and limits.");
  parser.option("--device", "D", "mark the device an index or name substring selects (default: $LONGSTREAM_DEVICE or the best)")
      .option("--kernels", "KEY=VALUE,...", "show the policy with these overrides: " + vk::kernel_override_help());
  ParsedArgs args = parser.parse(argc, argv);
  vk::KernelOverrides overrides;
  try {
    overrides = vk::environment_kernel_overrides().then(vk::parse_kernel_overrides(args.get("--kernels")));
  } catch (const vk::KernelPolicyError& e) {
    throw UsageError(e.what(), parser.usage());
  }
  vk::Instance instance;
  auto devices = vk::query_devices(instance.handle());
  if (devices.empty()) {
    std::cerr << "longstream devices: no Vulkan devices found (Debian: apt-get install mesa-vulkan-drivers)\n";
    return 1;
  }
  std::string selector = args.get("--device");
  if (selector.empty())
    if (const char* env = std::getenv("LONGSTREAM_DEVICE")) selector = env;
  const auto& chosen = vk::choose_device(devices, selector);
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
