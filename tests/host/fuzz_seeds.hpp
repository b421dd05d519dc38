#pragma once
// The generated part of the fuzzers' seed corpus (tests/fuzz/seeds/<target>/). The
// seeds are small, valid inputs that reach deep into each parser: checkpoints that use
// every pickle opcode, storage type and global the converter accepts, and the
// shared-storage, offset and non-contiguous tensors of the golden checkpoints (at toy
// size). fuzz_seeds_test.cpp checks that the committed files equal this output;
// regenerate them with
//   LONGSTREAM_UPDATE_FUZZ_SEEDS=1 ./build/tests/host_tests --gtest_filter='FuzzSeeds.*'
#include <string>
#include <vector>

namespace longstream::testing {

struct FuzzSeed {
  std::string target;  // folder under tests/fuzz/seeds/ (= fuzzer name without "_fuzzer")
  std::string name;    // file name
  std::string bytes;
};

std::vector<FuzzSeed> generated_fuzz_seeds();

// Every opcode the safe unpickler accepts, and the opcodes a pickle uses (walking its
// opcodes and arguments; throws std::runtime_error on an opcode it does not know).
std::vector<unsigned char> accepted_pickle_opcodes();
std::vector<unsigned char> pickle_opcodes_used(const std::string& pickle);

}  // namespace longstream::testing
