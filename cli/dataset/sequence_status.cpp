#include "cli/dataset/sequence_status.hpp"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

namespace longstream::cli {

bool run_output_complete(const std::string& dir) {
  std::ifstream in(std::filesystem::path(dir) / "summary.json");
  if (!in) return false;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("frames")) return false;
  if (j.contains("interrupted") && !(j["interrupted"].is_boolean() && !j["interrupted"].get<bool>())) return false;
  if (j.contains("stop_reason")) {
    const auto& r = j["stop_reason"];
    if (!r.is_string() || (r != "end of input" && r != "max frames")) return false;
  }
  return true;
}

}  // namespace longstream::cli
