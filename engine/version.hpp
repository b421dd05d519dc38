#pragma once
namespace longstream {
// Project version, from CMake's project(VERSION).
const char* version();
}  // namespace longstream
