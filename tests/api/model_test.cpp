// Model::load from the golden weight file and as random weights; bad files and options.
#include <fstream>

#include "engine/weights/random_weights.hpp"
#include "tests/api/api_fixture.hpp"

namespace longstream::testing {
namespace {

using ApiModel = DeviceTest;

TEST_F(ApiModel, LoadsTheGoldenFile) {
  // The file has 1104 tensors; the network reads 1101 of them (the engine's own count).
  EXPECT_EQ(golden_model().description(), golden_path("tiny_weights.safetensors") + " (1101 tensors)");
  EXPECT_EQ(golden_model().device().state(), api_device().state());
}

TEST_F(ApiModel, LoadsRandomWeights) {
  Model tiny = Model::load(api_device(), {.random_config = "tiny", .seed = 7});
  EXPECT_EQ(tiny.description(), "random weights (tiny, seed 7)");
  Model standard = Model::load(api_device(), {.random_config = "tiny"});
  EXPECT_EQ(standard.description(),
            "random weights (tiny, seed " + std::to_string(weights::RandomWeights::kDefaultSeed) + ")");
}

TEST_F(ApiModel, BadFilesAndOptionsAreInvalidArguments) {
  const std::string missing = temp_dir("api_model") + "/missing.safetensors";
  std::string m = message_of<InvalidArgument>([&] { Model::load(api_device(), {.path = missing}); });
  EXPECT_EQ(m.rfind("model: ", 0), 0u) << m;
  EXPECT_NE(m.find(missing), std::string::npos) << m;
  const std::string junk = temp_dir("api_model_junk") + "/junk.safetensors";
  std::ofstream(junk) << "this is not a safetensors file";
  m = message_of<InvalidArgument>([&] { Model::load(api_device(), {.path = junk}); });
  EXPECT_NE(m.find(junk), std::string::npos) << m;
  // A valid safetensors file that is not a model: tiny_io has no weights.
  m = message_of<InvalidArgument>([&] { Model::load(api_device(), {.path = golden_path("tiny_io.safetensors")}); });
  EXPECT_EQ(m.rfind("model: ", 0), 0u) << m;
  m = message_of<InvalidArgument>([&] { Model::load(api_device(), {.random_config = "huge"}); });
  EXPECT_NE(m.find("huge"), std::string::npos) << m;
  m = message_of<InvalidArgument>([&] { Model::load(api_device(), {}); });
  EXPECT_NE(m.find("random_config"), std::string::npos) << m;
  m = message_of<InvalidArgument>([&] { Model::load(api_device(), {.path = junk, .random_config = "tiny"}); });
  EXPECT_NE(m.find("not both"), std::string::npos) << m;
  for (const std::string& msg : {m})
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

TEST_F(ApiModel, F16WeightsNeedF16Storage) {
  Device no_f16 = Device::open({.kernels = "f16=off"});
  const std::string m = message_of<DeviceError>(
      [&] { Model::load(no_f16, {.random_config = "tiny", .weights = Precision::F16}); });
  EXPECT_NE(m.find("f16"), std::string::npos) << m;
  EXPECT_FALSE(no_f16.info().f16);
  // A session's f16 caches likewise.
  Model model = Model::load(no_f16, {.random_config = "tiny"});
  EXPECT_THROW(Session(model, {.kv_cache = Precision::F16}), DeviceError);
}

}  // namespace
}  // namespace longstream::testing
