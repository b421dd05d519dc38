// The ModelConfig field table: keys are unique, each row names its own member, and
// every field reads back what it writes (present and, for optional fields, absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/weights/builtin_configs.hpp"
#include "engine/weights/model_config_fields.hpp"
#include "tests/support/golden.hpp"

namespace longstream::weights::config_fields {
namespace {

// The golden tiny config sets every optional field (num_frames, weight_seed, weight_init, ...).
ModelConfig full() { return config_from_weights(longstream::testing::golden_file("tiny_weights.safetensors")); }

// Changes the field to another value that its rule still accepts.
void change(const Field& f, ModelConfig& c) {
  std::visit(
      [&](auto m) {
        if constexpr (std::is_member_object_pointer_v<decltype(m)>) {
          auto& v = c.*m;
          using T = std::remove_cvref_t<decltype(v)>;
          if constexpr (std::is_same_v<T, bool>) v = !v;
          else if constexpr (std::is_arithmetic_v<T>) v = v * 2 + 1;
          else if constexpr (std::is_same_v<T, std::string>) v = f.rule == Rule::kOptionalJson ? R"({"scheme":"test"})" : v + "x";
          else if constexpr (std::is_same_v<T, std::vector<int>>) v.push_back(7);
          else if constexpr (std::is_same_v<T, std::vector<std::string>>) v.push_back("x");
          else if constexpr (std::is_same_v<T, DptOutput>) v = {v.output_dim + 1, v.activation + "x", v.conf_activation + "y"};
          else if constexpr (std::is_same_v<T, ImageNormalization>) v = {{v.mean[0] + 0.5, v.mean[1], v.mean[2]}, v.std};
        }
      },
      f.member);
}

TEST(ConfigModelConfigFields, KeysAndMembersAreUnique) {
  std::set<std::string> keys;
  std::vector<Member> members;  // member pointers have == but no ordering
  for (const Field& f : fields()) {
    EXPECT_TRUE(keys.insert(f.key).second) << "duplicate key " << f.key;
    EXPECT_EQ(std::count(members.begin(), members.end(), f.member), 0) << "member listed twice: " << f.key;
    members.push_back(f.member);
  }
}

TEST(ConfigModelConfigFields, EveryFieldRoundTrips) {
  const ModelConfig base = full();
  for (const Field& f : fields()) {
    if (f.rule == Rule::kDerived) continue;
    ModelConfig changed = base;
    change(f, changed);
    EXPECT_NE(changed, base) << f.key << ": not changed, or shares its member";
    for (const ModelConfig& c : {base, changed}) {
      ConfigJson obj = ConfigJson::object();
      write(f, c, obj);
      EXPECT_TRUE(obj.contains(f.key)) << f.key;
      EXPECT_EQ(obj.size(), 1u) << f.key;
      ModelConfig back = base;
      read(f, ConfigObject(obj), back);
      EXPECT_EQ(back, c) << f.key;
    }
  }
}

TEST(ConfigModelConfigFields, AbsentOptionalFieldsRoundTrip) {
  const ModelConfig defaults;
  ModelConfig back = full();
  for (const Field& f : fields()) {
    if (f.rule == Rule::kDerived) continue;
    ConfigJson obj = ConfigJson::object();
    write(f, defaults, obj);
    const bool optional = f.rule == Rule::kOptionalNonNegative || f.rule == Rule::kOptionalString ||
                          f.rule == Rule::kOptionalCount || f.rule == Rule::kOptionalJson;
    EXPECT_EQ(obj.empty(), optional) << f.key;
    if (optional) read(f, ConfigObject(obj), back);
  }
  // Reading every optional field from an empty object reset exactly those fields.
  ModelConfig expected = full();
  expected.case_name.clear();
  expected.num_frames = 0;
  expected.vit_block.clear();
  expected.vit_pos_embed_interpolation.clear();
  expected.rope_positions.clear();
  expected.pose_encoding.clear();
  expected.dpt_upsample.clear();
  expected.weight_seed = -1;
  expected.weight_init_json.clear();
  expected.num_parameters = -1;
  EXPECT_EQ(back, expected);
}

TEST(ConfigModelConfigFields, PresetsRoundTripThroughJson) {
  for (const ModelConfig& c : {ModelConfig::released(), tiny_config(), full()}) EXPECT_EQ(ModelConfig::parse(c.to_json()), c);
}

}  // namespace
}  // namespace longstream::weights::config_fields
