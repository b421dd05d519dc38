#pragma once
// JSON text as Python's json.dump(obj, f, indent=2) writes it: two-space indents, one
// array element per line, ", " never, ": " after keys, floats as Python's repr ("1.0",
// "1e-05"), NaN/Infinity as Python writes them, non-ASCII escaped. So a file we write in an
// official layout (eval's metrics/<seq>.json, summary.json) reads the same as the
// official one, byte for byte where the values are equal.
#include <nlohmann/json.hpp>
#include <string>

namespace longstream::io {

std::string python_json_dump(const nlohmann::ordered_json& value);

// Writes python_json_dump(value) to `path`, whole or not at all (atomic_file.hpp); a
// failed write is a WriteFailed.
void write_python_json(const std::string& path, const nlohmann::ordered_json& value);

}  // namespace longstream::io
