// Replays the fuzzers' inputs through the same entry functions the fuzzers drive
// (tests/fuzz/fuzz_targets.hpp), in the ordinary build (and under ASan/UBSan in CI):
//   tests/fuzz/seeds/<target>/*        must be accepted (they exist to reach deep code);
//   tests/fuzz/regressions/<target>/*  inputs that once crashed a parser (or examples):
//                                      they must be accepted or rejected with the
//                                      parser's own error type; nothing else may escape.
// Adding a crash found by a fuzzer: copy libFuzzer's crash-<sha1> file into
// tests/fuzz/regressions/<target>/ with a descriptive name, fix the parser, and this
// test keeps it fixed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <exception>
#include <filesystem>
#include <set>
#include <typeinfo>

#include "engine/convert/crc32.hpp"
#include "engine/convert/zip_archive.hpp"
#include "tests/fuzz/fuzz_targets.hpp"
#include "tests/host/convert_test_archive.hpp"

namespace longstream::fuzz {
namespace {

namespace fs = std::filesystem;

struct Target {
  const char* name;  // folder under seeds/ and regressions/; the fuzzer is <name>_fuzzer
  bool (*run)(const uint8_t* data, size_t size);
};

const std::vector<Target>& targets() {
  static const std::vector<Target> list = {
      {"safetensors_header", safetensors_header},
      {"torch_pickle", torch_pickle},
      {"torch_checkpoint", torch_checkpoint},
      {"model_config", model_config},
      {"eval_inputs", eval_inputs},
      {"calibration_file", calibration_file},
      {"checkpoint_file", checkpoint_file},
  };
  return list;
}

const fs::path kFuzzDir = fs::path(LONGSTREAM_SOURCE_DIR) / "tests/fuzz";

std::vector<fs::path> inputs(const fs::path& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) return files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename().string().rfind("README", 0) != 0) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// "accepted", "rejected", or a description of what escaped the entry function.
std::string replay(const Target& t, const std::string& bytes) {
  const uint8_t empty = 0;
  const uint8_t* data = bytes.empty() ? &empty : reinterpret_cast<const uint8_t*>(bytes.data());
  try {
    return t.run(data, bytes.size()) ? "accepted" : "rejected";
  } catch (const InvariantError& e) {
    return std::string("invariant broken: ") + e.what();
  } catch (const std::exception& e) {
    return std::string("escaped ") + typeid(e).name() + ": " + e.what();
  } catch (...) {
    return "escaped a non-std exception";
  }
}

// The fuzz build skips the ZIP CRC-32; this build verifies it. To reach the code a
// fuzz-found checkpoint reached, replay it also with every entry's CRC made right.
std::string with_recomputed_crcs(std::string bytes) {
  std::vector<std::pair<std::string, std::pair<uint32_t, uint32_t>>> fixes;  // name, (stored, actual)
  try {
    auto zip = convert::ZipArchive::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "replay");
    for (const auto& e : zip.entries()) {
      const uint32_t actual = convert::crc32(zip.data(e));
      if (actual != e.crc32) fixes.push_back({e.name, {e.crc32, actual}});
    }
  } catch (const convert::CheckpointError&) {
    return bytes;  // the ZIP layer rejects it before any CRC is looked at
  }
  auto u16 = [&](size_t p) { return static_cast<uint32_t>(static_cast<uint8_t>(bytes[p]) | (static_cast<uint8_t>(bytes[p + 1]) << 8)); };
  auto u32 = [&](size_t p) { return u16(p) | (u16(p + 2) << 16); };
  // Central directory headers ("PK\1\2") naming the entry with the stored CRC.
  for (const auto& [name, crcs] : fixes) {
    for (size_t p = bytes.find("PK\x01\x02"); p != std::string::npos && p + 46 + name.size() <= bytes.size();
         p = bytes.find("PK\x01\x02", p + 1)) {
      if (u16(p + 28) == name.size() && u32(p + 16) == crcs.first && bytes.compare(p + 46, name.size(), name) == 0)
        for (int i = 0; i < 4; ++i) bytes[p + 16 + static_cast<size_t>(i)] = static_cast<char>((crcs.second >> (8 * i)) & 0xff);
    }
  }
  return bytes;
}

TEST(FuzzRegressions, EveryTargetHasSeedsAndNoFolderIsUnknown) {
  std::set<std::string> known;
  for (const Target& t : targets()) {
    known.insert(t.name);
    EXPECT_FALSE(inputs(kFuzzDir / "seeds" / t.name).empty()) << "no seeds for " << t.name;
    EXPECT_TRUE(fs::is_directory(kFuzzDir / "regressions" / t.name)) << "no regressions folder for " << t.name;
  }
  for (const char* kind : {"seeds", "regressions"}) {
    for (const auto& e : fs::directory_iterator(kFuzzDir / kind)) {
      if (e.is_directory()) {
        EXPECT_TRUE(known.count(e.path().filename().string())) << e.path() << ": no such target";
      }
    }
  }
}

TEST(FuzzRegressions, SeedsAreAccepted) {
  for (const Target& t : targets())
    for (const fs::path& f : inputs(kFuzzDir / "seeds" / t.name))
      EXPECT_EQ(replay(t, testing::read_file(f.string())), "accepted") << f;
}

TEST(FuzzRegressions, RegressionInputsAreHandled) {
  size_t replayed = 0;
  for (const Target& t : targets()) {
    for (const fs::path& f : inputs(kFuzzDir / "regressions" / t.name)) {
      const std::string bytes = testing::read_file(f.string());
      std::string outcome = replay(t, bytes);
      EXPECT_TRUE(outcome == "accepted" || outcome == "rejected") << f << ": " << outcome;
      if (std::string(t.name) == "torch_checkpoint") {
        outcome = replay(t, with_recomputed_crcs(bytes));
        EXPECT_TRUE(outcome == "accepted" || outcome == "rejected") << f << " (CRCs recomputed): " << outcome;
      }
      ++replayed;
    }
  }
  EXPECT_GT(replayed, 0u) << "tests/fuzz/regressions/ is empty: the replay is not exercised";
}

// The replay helper itself: a checkpoint whose storage CRC is wrong is rejected as
// is, and accepted once the CRCs are recomputed.
TEST(FuzzRegressions, RecomputedCrcsReachPastTheChecksum) {
  testing::PickleWriter p;
  p.proto().empty_dict().unicode("w").tensor("0", 2, 0, {2}, {1}).setitem().stop();
  std::string bytes = testing::build_checkpoint("ck", p.bytes(), {{"0", testing::float_bytes({1.0f, 2.0f})}});
  const size_t at = bytes.find(testing::float_bytes({1.0f, 2.0f}));
  ASSERT_NE(at, std::string::npos);
  bytes[at] ^= 0x01;
  const Target& t = targets()[2];
  EXPECT_EQ(replay(t, bytes), "rejected");
  EXPECT_EQ(replay(t, with_recomputed_crcs(bytes)), "accepted");
}

}  // namespace
}  // namespace longstream::fuzz
