// Device::open, list_devices and the kernel policy through the public API; bad choices are
// the documented exceptions with the engine's messages.
#include "tests/api/api_fixture.hpp"

namespace longstream::testing {
namespace {

using ApiDevice = DeviceTest;

TEST_F(ApiDevice, ListsTheDevicesAndOpensTheBest) {
  const auto devices = list_devices();
  ASSERT_FALSE(devices.empty());
  for (size_t i = 0; i < devices.size(); ++i) {
    EXPECT_EQ(devices[i].index, int(i));
    EXPECT_FALSE(devices[i].name.empty());
    EXPECT_FALSE(devices[i].driver.empty());
    EXPECT_GT(devices[i].memory_bytes, 0u);
    EXPECT_TRUE(devices[i].type == "discrete" || devices[i].type == "integrated" || devices[i].type == "virtual" ||
                devices[i].type == "cpu" || devices[i].type == "other")
        << devices[i].type;
  }
  const DeviceInfo info = api_device().info();
  EXPECT_EQ(info.name, ctx().device().caps().name);  // the engine's own choice
  EXPECT_EQ(info.name, devices[size_t(info.index)].name);
  EXPECT_EQ(info.f16, ctx().device().use_fp16());
  EXPECT_EQ(api_device().kernel_policy(), ctx().device().kernel_policy().describe());
  EXPECT_EQ(api_device().kernel_policy().rfind("gemm=", 0), 0u) << api_device().kernel_policy();
}

TEST_F(ApiDevice, OpensByNameWithKernelOverrides) {
  const std::string name = api_device().info().name;
  Device d = Device::open({.device = name.substr(0, 4), .kernels = "norm=shared,subgroups=off"});
  EXPECT_EQ(d.info().name, name);
  EXPECT_NE(d.kernel_policy().find("norm=shared"), std::string::npos) << d.kernel_policy();
  EXPECT_NE(d.kernel_policy().find("subgroups=off"), std::string::npos) << d.kernel_policy();
  Device copy = d;  // a handle: the same device
  EXPECT_EQ(copy.state(), d.state());
}

TEST_F(ApiDevice, BadChoicesAreClearErrors) {
  const std::string none = message_of<DeviceError>([] { Device::open({.device = "no-such-device-xyz"}); });
  EXPECT_EQ(none.rfind("device: ", 0), 0u) << none;
  EXPECT_NE(none.find("no-such-device-xyz"), std::string::npos) << none;
  EXPECT_EQ(none.find('\n'), std::string::npos) << none;
  const std::string key = message_of<InvalidArgument>([] { Device::open({.kernels = "gemm=fastest"}); });
  EXPECT_NE(key.find("fastest"), std::string::npos) << key;
  const std::string form = message_of<InvalidArgument>([] { Device::open({.kernels = "speed"}); });
  EXPECT_NE(form.find("key=value"), std::string::npos) << form;
  // Both are longstream::Error too.
  EXPECT_THROW(Device::open({.kernels = "speed"}), Error);
}

}  // namespace
}  // namespace longstream::testing
