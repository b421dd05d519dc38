// The libFuzzer entry point of one fuzzer executable; LONGSTREAM_FUZZ_ENTRY names the
// function of fuzz_targets.hpp it drives (set per target in CMakeLists.txt). An
// InvariantError or any other exception escaping the entry aborts, which libFuzzer
// reports as a crash with the input that caused it.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  (void)longstream::fuzz::LONGSTREAM_FUZZ_ENTRY(data, size);
  return 0;
}
