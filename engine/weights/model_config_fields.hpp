#pragma once
// The one list of ModelConfig's JSON fields: key, member and validation rule, in the
// order to_json() writes them. parse(), to_json() and the tests walk this table, so a
// new field is one member in model_config.hpp plus one row in model_config_fields.cpp.
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "engine/weights/config_object.hpp"
#include "engine/weights/model_config.hpp"

namespace longstream::weights::config_fields {

enum class Rule {
  kPositive,             // int >= 1
  kNonNegative,          // int >= 0
  kOptionalNonNegative,  // int >= 0; absent = 0, not written when 0
  kPositiveNumber,       // finite double > 0
  kAnyNumber,            // finite double
  kBoolean,
  kString,
  kOptionalString,       // absent = "", not written when empty
  kIntList,              // at least min_size integers, each >= min_value
  kStringList,
  kDptOutput,            // {output_dim, activation, conf_activation}
  kNormalization,        // {mean: [3 numbers], std: [3 numbers]}
  kOptionalCount,        // int64 >= 0; absent = -1, not written when negative
  kOptionalJson,         // any JSON value, kept as its dump(); absent = "", not written when empty
  kDerived,              // written from other fields; parse() only cross-checks it (check_consistency)
};

// parse() reads group by group, each in table order, so that a config with several bad
// fields reports the same first error as ever: the input description first, then the
// network and the weights' provenance, free-text notes last.
enum class Group { kInput, kModel, kNotes };

using Derived = ConfigJson (*)(const ModelConfig&);
using Member = std::variant<int ModelConfig::*, int64_t ModelConfig::*, double ModelConfig::*, bool ModelConfig::*,
                            std::string ModelConfig::*, std::vector<int> ModelConfig::*,
                            std::vector<std::string> ModelConfig::*, DptOutput ModelConfig::*,
                            ImageNormalization ModelConfig::*, Derived>;

struct Field {
  const char* key;
  Rule rule;
  Member member;
  Group group = Group::kModel;
  int min_size = 0;   // kIntList only
  int min_value = 0;  // kIntList only
};

// Every field, in to_json() order.
std::span<const Field> fields();

// Sets the field of `c` from `obj` (the absent value for an absent optional field).
// Throws ConfigError naming the field. kDerived fields are left alone.
void read(const Field& f, const ConfigObject& obj, ModelConfig& c);
// Adds the field to `obj`, unless it is optional and absent.
void write(const Field& f, const ModelConfig& c, ConfigJson& obj);

}  // namespace longstream::weights::config_fields
