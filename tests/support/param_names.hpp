#pragma once
// Test names from string parameters ("tiny_bare.pt" -> tiny_bare_pt), so ctest lists
// readable names (tests are discovered with NO_PRETTY_VALUES).
#include <gtest/gtest.h>

#include <cctype>
#include <string>

namespace longstream::testing {

struct StringParamName {
  template <typename P>
  std::string operator()(const ::testing::TestParamInfo<P>& info) const {
    std::string s = info.param;
    for (char& c : s)
      if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
    return s;
  }
};

}  // namespace longstream::testing
