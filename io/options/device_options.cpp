#include "io/options/device_options.hpp"

#include "runtime/vk_error.hpp"

namespace longstream::io {

void add_device_options(ArgParser& parser) {
  parser.option("--device", "D", "Vulkan device index or name substring (default: $LONGSTREAM_DEVICE or the best)")
      .option("--weights-dtype", "f32|f16|int8",
              "storage of weight matrices on the device (int8: per-channel codes and f32 scales, docs/numerics.md)",
              false, "f32")
      .option("--kv-dtype", "f32|f16|int8",
              "storage of the streaming K/V caches (f16 halves their memory, int8 with per token and head scales "
              "quarters it)",
              false, "f32")
      .option("--kernels", "KEY=VALUE,...", "override the kernel policy: " + vk::kernel_override_help())
      .flag("--validation", "enable the Khronos validation layer (also LONGSTREAM_VALIDATION=1)");
}

DeviceChoice device_choice(const ParsedArgs& args) {
  DeviceChoice c;
  c.device = args.get("--device");
  std::string dtype = args.get("--weights-dtype", "f32");
  if (dtype == "f16") c.weights_dtype = graph::DType::F16;
  else if (dtype == "int8") c.weights_dtype = graph::DType::I8;
  else if (dtype != "f32") throw UsageError("--weights-dtype must be f32, f16 or int8, got '" + dtype + "'", args.usage());
  std::string kv = args.get("--kv-dtype", "f32");
  if (kv == "f16") c.kv_dtype = graph::DType::F16;
  else if (kv == "int8") c.kv_dtype = graph::DType::I8;
  else if (kv != "f32") throw UsageError("--kv-dtype must be f32, f16 or int8, got '" + kv + "'", args.usage());
  c.validation = args.has("--validation");
  try {
    c.kernels = vk::parse_kernel_overrides(args.get("--kernels"));
  } catch (const vk::KernelPolicyError& e) {
    throw UsageError(e.what(), args.usage());
  }
  return c;
}

vk::DeviceOptions device_options(const DeviceChoice& choice) {
  return vk::DeviceOptions{choice.device, choice.validation, choice.kernels};
}

void check_dtypes_supported(const vk::Device& device, const DeviceChoice& choice) {
  if (choice.weights_dtype == graph::DType::I8 && !device.caps().storage_buffer_8bit)
    throw vk::DeviceUnsupported("--weights-dtype int8: " + device.caps().name +
                                " lacks storageBuffer8BitAccess (8-bit storage buffers); use f16 or f32");
  const char* option = choice.weights_dtype == graph::DType::F16 ? "--weights-dtype f16"
                       : choice.kv_dtype == graph::DType::F16    ? "--kv-dtype f16"
                                                                 : nullptr;
  if (option) device.require_fp16(option, "f32");
  if (choice.kv_dtype == graph::DType::I8) device.require_int8("--kv-dtype int8", "--kv-dtype f16 or f32");
}

}  // namespace longstream::io
