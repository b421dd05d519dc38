// Python float repr formatting (io/formats/python_float.hpp). Expected strings were
// produced by CPython's repr(); the hex literals are the exact doubles.
#include <gtest/gtest.h>

#include <charconv>
#include <cstring>
#include <cmath>
#include <random>
#include <string>

#include "io/formats/python_float.hpp"

namespace {

using longstream::io::python_float_repr;

TEST(OutputsPythonFloat, MatchesCPythonRepr) {
  const struct {
    double value;
    const char* repr;
  } cases[] = {
      {0x1.999999999999ap-4, "0.1"},
      {0x1.99999a0000000p-4, "0.10000000149011612"},
      {0x1.4f8b588e368f1p-17, "1e-05"},
      {0x1.1c37937e08000p+53, "1e+16"},
      {0x1.c6bf526340000p+49, "1000000000000000.0"},
      {0x1.b69b4ba630f35p+56, "1.2345678901234568e+17"},
      {0x1.a36e2eb1c432dp-14, "0.0001"},
      {0x1.8000000000000p+1, "3.0"},
      {-0x1.4000000000000p+1, "-2.5"},
      {0x0.0000000000001p-1022, "5e-324"},
      {0x1.fffffffffffffp+1023, "1.7976931348623157e+308"},
      {0x1.3333333333334p-2, "0.30000000000000004"},
      {0x1.9000000000000p+6, "100.0"},
      {0x1.3a92a30553261p-10, "0.0012"},
      {0x1.c000000000000p+4, "28.0"},
      {0x1.c4cccc0000000p+6, "113.19999694824219"},
      {-0x1.550e500000000p-1, "-0.6661248207092285"},
      {0x1.0f0cf064dd592p+73, "1e+22"},
      {0x1.421f5f40d8376p-23, "1.5e-07"},
      {-0x1.a36e2eb1c432dp-14, "-0.0001"},
      {0x1.1c37937e07fffp+53, "9999999999999998.0"},
      {0x1.0c6f7a0000000p-20, "9.999999974752427e-07"},
      {0x0.0000000000003p-1022, "1.5e-323"},
      {0x1.ff933c0000000p+127, "3.3999999521443642e+38"},
      {0x1.81cd6c8b43958p+13, "12345.678"},
      {0x1.a36d1bd105b06p-14, "9.9999e-05"},
      {0x1.0000000000000p+0, "1.0"},
      {0x1.1800000000000p+5, "35.0"},
      {0x1.a36e3171742f0p-14, "0.00010000001"},
      {0x1.18b54f22aeb03p+50, "1234567890123456.8"},
      {0x1.0000000000000p-1, "0.5"},
      {0x1.0000000000000p+60, "1.152921504606847e+18"},
      {-0x1.d403860000000p+2, "-7.31271505355835"},
      {0x1.bcb7160000000p+2, "6.94867467880249"},
      {0x1.51a1aa0000000p+2, "5.275492191314697"},
      {-0x1.3982fc0000000p+2, "-4.898619651794434"},
      {-0x1.75f52a0000000p-4, "-0.09129825979471207"},
      {-0x1.029b120000000p+0, "-1.0101786851882935"},
      {0x1.8413f80000000p+1, "3.0318593978881836"},
      {0x1.7190de0000000p+2, "5.7744669914245605"},
      {-0x1.03ee0c0000000p+3, "-8.122808456420898"},
      {-0x1.2ddb8c0000000p+3, "-9.433050155639648"},
      {0x1.adc7820000000p+2, "6.715301990509033"},
      {-0x1.583b8c0000000p+0, "-1.344658613204956"},
      {0x1.3a519e0000000p-15, "3.7469722883543e-05"},
      {0x1.1afe480000000p-30, "1.029523577500413e-09"},
      {0x1.f8eba80000000p-22, "4.702438900494599e-07"},
      {0x1.6610440000000p-16, "2.1342249965528026e-05"},
      {0x1.9520fc0000000p-26, "2.3581602448530248e-08"},
      {0x1.ec4b220000000p-12, "0.0004694876552093774"},
  };
  for (const auto& c : cases) EXPECT_EQ(python_float_repr(c.value), c.repr) << std::hexfloat << c.value;
}

TEST(OutputsPythonFloat, SpecialValues) {
  EXPECT_EQ(python_float_repr(0.0), "0.0");
  EXPECT_EQ(python_float_repr(-0.0), "-0.0");
  EXPECT_EQ(python_float_repr(INFINITY), "inf");
  EXPECT_EQ(python_float_repr(-INFINITY), "-inf");
  EXPECT_EQ(python_float_repr(NAN), "nan");
}

TEST(OutputsPythonFloat, RoundTripsRandomFloat32AndDoubles) {
  std::mt19937_64 rng(42);
  for (int i = 0; i < 20000; ++i) {
    uint64_t bits = rng();
    double d;
    if (i % 2) {
      float f;
      uint32_t b32 = uint32_t(bits);
      std::memcpy(&f, &b32, 4);
      d = f;
    } else {
      std::memcpy(&d, &bits, 8);
    }
    if (!std::isfinite(d)) continue;
    const std::string s = python_float_repr(d);
    double back = 0;
    auto r = std::from_chars(s.data(), s.data() + s.size(), back);
    ASSERT_EQ(r.ptr, s.data() + s.size()) << s;
    EXPECT_EQ(back, d) << s;
    const bool has_exp = s.find('e') != std::string::npos;
    EXPECT_TRUE(has_exp || s.find('.') != std::string::npos) << s;
  }
}

}  // namespace
