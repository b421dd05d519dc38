#include "io/formats/python_json.hpp"

#include <cmath>
#include <stdexcept>

#include "io/formats/atomic_file.hpp"
#include "io/formats/python_float.hpp"

namespace longstream::io {

namespace {

std::string float_text(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return python_float_repr(v);
}

void dump(const nlohmann::ordered_json& v, int indent, std::string& out) {
  const std::string pad(size_t(indent + 2), ' '), close(size_t(indent), ' ');
  switch (v.type()) {
    case nlohmann::json::value_t::object: {
      if (v.empty()) {
        out += "{}";
        return;
      }
      out += "{\n";
      bool first = true;
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (!first) out += ",\n";
        first = false;
        out += pad + nlohmann::json(it.key()).dump(-1, ' ', true) + ": ";
        dump(it.value(), indent + 2, out);
      }
      out += "\n" + close + "}";
      return;
    }
    case nlohmann::json::value_t::array: {
      if (v.empty()) {
        out += "[]";
        return;
      }
      out += "[\n";
      for (size_t i = 0; i < v.size(); ++i) {
        if (i) out += ",\n";
        out += pad;
        dump(v[i], indent + 2, out);
      }
      out += "\n" + close + "]";
      return;
    }
    case nlohmann::json::value_t::number_float:
      out += float_text(v.get<double>());
      return;
    default:
      out += v.dump(-1, ' ', true);  // strings, integers, booleans, null
  }
}

}  // namespace

std::string python_json_dump(const nlohmann::ordered_json& value) {
  std::string out;
  dump(value, 0, out);
  return out;
}

void write_python_json(const std::string& path, const nlohmann::ordered_json& value) {
  write_file_atomically(path, python_json_dump(value));
}

}  // namespace longstream::io
