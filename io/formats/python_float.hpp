#pragma once
// Python's repr() of a float (a double): the shortest digit string that round-trips,
// laid out with Python's rules: positional notation for 1e-4 <= |x| < 1e16 with at
// least one digit after the point ("3.0", "0.0001", "1000000000000000.0"), otherwise
// scientific with a signed, at least two-digit exponent ("1e-05", "1.5e+16"); "nan",
// "inf", "-inf", "-0.0". The official pose files print float32 values this way
// (str(float(x)) of the value promoted to double).
#include <string>

namespace longstream::io {

std::string python_float_repr(double value);

}  // namespace longstream::io
