#pragma once
// A --results file (one JSON object per line) as the tests read it.
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/cli_runner.hpp"

namespace longstream::testing {

inline std::vector<nlohmann::json> read_json_lines(const std::string& path) {
  std::vector<nlohmann::json> lines;
  std::istringstream in(read_text(path));
  for (std::string l; std::getline(in, l);) lines.push_back(nlohmann::json::parse(l));
  return lines;
}

// Complete lines written so far (a file being written may end in a partial one).
inline size_t count_lines(const std::string& path) {
  const std::string t = read_text(path);
  return size_t(std::count(t.begin(), t.end(), '\n'));
}

}  // namespace longstream::testing
