#pragma once
// Project version, from CMake's project(VERSION): the public API's longstream::version(),
// defined in version.cpp (longstream_host) and exported by the shared library.
#include "longstream/version.hpp"
