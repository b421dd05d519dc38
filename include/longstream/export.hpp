#pragma once
// LONGSTREAM_API marks what the shared library exports; it is built with hidden symbols.
#define LONGSTREAM_API __attribute__((visibility("default")))
