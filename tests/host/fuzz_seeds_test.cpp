// The fuzzers' generated seed corpus (tests/fuzz/seeds/) is committed, up to date with
// its generator (tests/host/fuzz_seeds.cpp), and reaches what it is meant to reach:
// every pickle opcode the unpickler accepts, every storage type, and the shared,
// offset and non-contiguous storage cases of the golden checkpoints.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <set>

#include "engine/convert/torch_checkpoint.hpp"
#include "engine/convert/unpickler.hpp"
#include "tests/host/convert_test_archive.hpp"
#include "tests/host/fuzz_seeds.hpp"

namespace longstream::testing {
namespace {

namespace fs = std::filesystem;

const fs::path kSeedDir = fs::path(LONGSTREAM_SOURCE_DIR) / "tests/fuzz/seeds";

std::string hex(unsigned char op) {
  static const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[op >> 4] + digits[op & 15];
}

TEST(FuzzSeeds, CommittedSeedsMatchTheGenerator) {
  const bool update = std::getenv("LONGSTREAM_UPDATE_FUZZ_SEEDS") != nullptr;
  for (const FuzzSeed& seed : generated_fuzz_seeds()) {
    const fs::path path = kSeedDir / seed.target / seed.name;
    if (update) {
      fs::create_directories(path.parent_path());
      write_file(path.string(), seed.bytes);
      continue;
    }
    ASSERT_TRUE(fs::exists(path)) << path << " is missing; regenerate with LONGSTREAM_UPDATE_FUZZ_SEEDS=1";
    EXPECT_EQ(read_file(path.string()), seed.bytes)
        << path << " differs from its generator; regenerate with LONGSTREAM_UPDATE_FUZZ_SEEDS=1";
  }
}

// The opcode table of the seed checker is the unpickler's: probing each byte value
// after PROTO 2 tells an accepted opcode (any other error) from an unsupported one.
TEST(FuzzSeeds, OpcodeTableMatchesTheUnpickler) {
  std::set<unsigned char> accepted;
  for (int op = 0; op < 256; ++op) {
    const std::string bytes = std::string("\x80\x02", 2) + static_cast<char>(op);
    try {
      (void)convert::unpickle({reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size()}, "probe",
                              [](const convert::StorageRef&) {});
      accepted.insert(static_cast<unsigned char>(op));
    } catch (const convert::CheckpointError& e) {
      if (std::string(e.what()).find("unsupported opcode") == std::string::npos)
        accepted.insert(static_cast<unsigned char>(op));
    }
  }
  const auto table = accepted_pickle_opcodes();
  EXPECT_EQ(accepted, std::set<unsigned char>(table.begin(), table.end()));
}

TEST(FuzzSeeds, PickleSeedsUseEveryAcceptedOpcode) {
  std::set<unsigned char> used;
  for (const FuzzSeed& seed : generated_fuzz_seeds()) {
    if (seed.target != "torch_pickle") continue;
    for (unsigned char op : pickle_opcodes_used(seed.bytes)) used.insert(op);
  }
  for (unsigned char op : accepted_pickle_opcodes()) EXPECT_TRUE(used.count(op)) << "no seed uses opcode " << hex(op);
}

TEST(FuzzSeeds, CheckpointSeedsCoverTheGoldenStorageCases) {
  bool shared = false, offset = false, non_contiguous = false, stride_zero = false, scalar = false, empty = false,
       sampler = false;
  std::set<weights::DType> dtypes;
  std::set<std::string> sources;
  for (const FuzzSeed& seed : generated_fuzz_seeds()) {
    if (seed.target != "torch_checkpoint") continue;
    SCOPED_TRACE(seed.name);
    auto ckpt = convert::TorchCheckpoint::from_memory(reinterpret_cast<const uint8_t*>(seed.bytes.data()),
                                                      seed.bytes.size(), seed.name);
    const convert::StateDict sd = convert::select_state_dict(ckpt);
    sources.insert(sd.source);
    sampler = sampler || sd.stripped_sampler_prefix;
    std::set<const convert::StorageRef*> storages;
    for (const auto& [name, t] : sd.tensors) {
      shared = shared || !storages.insert(t->storage).second;
      offset = offset || t->offset > 0;
      non_contiguous = non_contiguous || !t->is_contiguous();
      for (int64_t s : t->strides) stride_zero = stride_zero || s == 0;
      scalar = scalar || t->shape.empty();
      empty = empty || t->numel() == 0;
      if (t->storage->dtype) dtypes.insert(*t->storage->dtype);
      std::vector<float> out(t->numel());
      EXPECT_NO_THROW(ckpt.copy_tensor(*t, weights::DType::F32, reinterpret_cast<uint8_t*>(out.data()))) << name;
    }
  }
  EXPECT_TRUE(shared && offset && non_contiguous && stride_zero && scalar && empty && sampler);
  EXPECT_EQ(dtypes.size(), 10u);
  EXPECT_EQ(sources, (std::set<std::string>{"model", "state_dict", "top level"}));
}

}  // namespace
}  // namespace longstream::testing
