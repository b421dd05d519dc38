#pragma once
// Size checks shared by the reference ops: one-line messages naming the op and operand.
#include <cstddef>
#include <stdexcept>
#include <string>

namespace longstream::reference::detail {

inline void require(bool condition, const char* op, const std::string& what) {
  if (!condition) throw std::invalid_argument(std::string(op) + ": " + what);
}

inline void require_size(size_t actual, size_t expected, const char* op, const char* operand) {
  if (actual != expected) {
    throw std::invalid_argument(std::string(op) + ": " + operand + " has " +
                                std::to_string(actual) + " elements, expected " +
                                std::to_string(expected));
  }
}

}  // namespace longstream::reference::detail
