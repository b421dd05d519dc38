// The public exceptions (longstream/error.hpp) from the engine's: each keeps its message.
#include <new>

#include "engine/api/api_state.hpp"
#include "engine/preprocess/rgb_image.hpp"
#include "engine/weights/mapped_file.hpp"
#include "engine/weights/model_config.hpp"
#include "engine/weights/safetensors.hpp"
#include "engine/weights/weight_set.hpp"
#include "longstream/error.hpp"
#include "runtime/kernel_policy.hpp"
#include "runtime/vk_error.hpp"

namespace longstream::api {

void rethrow_translated(const char* area) {
  const std::string prefix = std::string(area) + ": ";
  try {
    throw;
  } catch (const Error&) {
    throw;
  } catch (const vk::DeviceUnsupported& e) {
    throw DeviceError(prefix + e.what());
  } catch (const vk::VulkanError& e) {
    throw DeviceError(prefix + e.what());
  } catch (const vk::KernelPolicyError& e) {  // a kernel the device cannot run
    throw DeviceError(prefix + e.what());
  } catch (const preprocess::PreprocessError& e) {
    throw InvalidArgument(prefix + e.what());
  } catch (const weights::SafetensorsError& e) {
    throw InvalidArgument(prefix + e.what());
  } catch (const weights::MappedFileError& e) {
    throw InvalidArgument(prefix + e.what());
  } catch (const weights::WeightError& e) {
    throw InvalidArgument(prefix + e.what());
  } catch (const weights::ConfigError& e) {
    throw InvalidArgument(prefix + e.what());
  } catch (const std::invalid_argument& e) {
    throw InvalidArgument(prefix + e.what());
  } catch (const std::bad_alloc&) {
    throw Error(prefix + "out of host memory");
  } catch (const std::exception& e) {
    throw Error(prefix + e.what());
  } catch (...) {
    throw Error(prefix + "unknown error");
  }
}

}  // namespace longstream::api
