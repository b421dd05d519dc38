// Malformed and hostile checkpoints: each must fail with a one-line error naming the
// file and the problem, never crash, and never execute anything.
#include <gtest/gtest.h>

#include "engine/convert/torch_checkpoint.hpp"
#include "engine/convert/unpickler.hpp"
#include "tests/host/convert_test_archive.hpp"
#include "tests/support/golden.hpp"

namespace longstream::convert {
namespace {

using longstream::testing::build_checkpoint;
using longstream::testing::build_zip;
using longstream::testing::float_bytes;
using longstream::testing::PickleWriter;

std::string load_error(const std::string& bytes) {
  try {
    TorchCheckpoint ckpt =
        TorchCheckpoint::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "bad.pt");
    StateDict sd = select_state_dict(ckpt);
    for (const auto& [name, t] : sd.tensors) {
      std::vector<float> out(t->numel());
      ckpt.copy_tensor(*t, weights::DType::F32, reinterpret_cast<uint8_t*>(out.data()));
    }
  } catch (const CheckpointError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const std::string& bytes, const std::string& fragment) {
  const std::string msg = load_error(bytes);
  ASSERT_FALSE(msg.empty()) << "accepted; expected an error mentioning: " << fragment;
  EXPECT_EQ(msg.rfind("bad.pt: ", 0), 0u) << msg;
  EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
}

// {"w": tensor of 4 floats over storage "0"}
std::string one_tensor_pickle(int64_t storage_numel = 4, int64_t offset = 0, std::vector<int64_t> shape = {2, 2},
                              std::vector<int64_t> strides = {2, 1}) {
  PickleWriter p;
  p.proto().empty_dict().unicode("w").tensor("0", storage_numel, offset, shape, strides).setitem().stop();
  return p.bytes();
}

const std::string kFourFloats = float_bytes({1, 2, 3, 4});

TEST(ConvertBadInput, HandMadeCheckpointLoads) {
  const std::string bytes = build_checkpoint("anyname", one_tensor_pickle(), {{"0", kFourFloats}});
  EXPECT_EQ(load_error(bytes), "");
  TorchCheckpoint ckpt = TorchCheckpoint::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "ok.pt");
  EXPECT_EQ(ckpt.root_folder(), "anyname");
  // Transposed view of the same storage.
  const std::string t = build_checkpoint("r", one_tensor_pickle(4, 0, {2, 2}, {1, 2}), {{"0", kFourFloats}});
  TorchCheckpoint c2 = TorchCheckpoint::from_memory(reinterpret_cast<const uint8_t*>(t.data()), t.size(), "t.pt");
  auto sd = select_state_dict(c2);
  std::vector<float> out(4);
  c2.copy_tensor(*sd.tensors[0].second, weights::DType::F32, reinterpret_cast<uint8_t*>(out.data()));
  EXPECT_EQ(out, (std::vector<float>{1, 3, 2, 4}));
}

TEST(ConvertBadInput, TruncatedZip) {
  const std::string good = build_checkpoint("ck", one_tensor_pickle(), {{"0", kFourFloats}});
  expect_error(good.substr(0, good.size() / 2), "no end-of-central-directory record");
  expect_error(good.substr(0, 10), "too short");
  // Every truncation is rejected cleanly.
  for (size_t n = 0; n < good.size(); ++n) EXPECT_FALSE(load_error(good.substr(0, n)).empty()) << n;
  // The golden checkpoint cut in half.
  const std::string real = longstream::testing::read_file(longstream::testing::golden_path("checkpoints/tiny_bare.pt"));
  expect_error(real.substr(0, real.size() / 2), "no end-of-central-directory record");
  EXPECT_THROW(TorchCheckpoint::open("/nonexistent/x.pt"), CheckpointError);
}

TEST(ConvertBadInput, MissingStorageEntry) {
  expect_error(build_checkpoint("ck", one_tensor_pickle(), {}),
               "storage '0' named by the pickle has no entry 'ck/data/0' in the archive");
}

TEST(ConvertBadInput, StorageTooSmallOrViewOutside) {
  expect_error(build_checkpoint("ck", one_tensor_pickle(8), {{"0", kFourFloats}}), "too few for 8 elements of F32");
  expect_error(build_checkpoint("ck", one_tensor_pickle(4, 1), {{"0", kFourFloats}}),
               "reaches element 4 of storage '0', which has 4");
  expect_error(build_checkpoint("ck", one_tensor_pickle(4, 0, {2, 2}, {2}), {{"0", kFourFloats}}),
               "size and stride have different lengths");
}

TEST(ConvertBadInput, UnexpectedOpcode) {
  std::string pickle = one_tensor_pickle();
  pickle.insert(pickle.size() - 1, "i__main__\nEvil\n");  // INST: protocol 0 object creation
  expect_error(build_checkpoint("ck", pickle, {{"0", kFourFloats}}), "pickle: unsupported opcode 0x69 ('i') at byte");
  std::string garbage = one_tensor_pickle();
  garbage[3] = '\xff';
  expect_error(build_checkpoint("ck", garbage, {{"0", kFourFloats}}), "unsupported opcode 0xff");
  PickleWriter ext;
  ext.proto().byte(0x82).byte(1).stop();  // EXT1: extension registry lookup
  expect_error(build_checkpoint("ck", ext.bytes(), {}), "unsupported opcode 0x82");
}

TEST(ConvertBadInput, DisallowedGlobal) {
  PickleWriter p;
  p.proto().global("os", "system").mark().unicode("echo pwned").tuple().reduce().stop();
  expect_error(build_checkpoint("ck", p.bytes(), {}), "refusing to call global 'os.system'");
  PickleWriter q;
  q.proto().global("builtins", "eval").mark().unicode("1+1").tuple().reduce().stop();
  expect_error(build_checkpoint("ck", q.bytes(), {}), "refusing to call global 'builtins.eval'");
  // A global called through NEWOBJ stays an opaque value; BUILD on a non-object is refused.
  PickleWriter r;
  r.proto().global("some.module", "Thing").empty_tuple().byte(0x81).empty_dict().op('b').stop();
  EXPECT_EQ(load_error(build_checkpoint("ck", r.bytes(), {})), "bad.pt: the top level of the checkpoint is object some.module.Thing, not a dict");
  PickleWriter s;
  s.proto().empty_list().empty_dict().op('b').stop();
  expect_error(build_checkpoint("ck", s.bytes(), {}), "BUILD on a list");
}

TEST(ConvertBadInput, MalformedPickles) {
  PickleWriter underflow;
  underflow.proto().setitem().stop();
  expect_error(build_checkpoint("ck", underflow.bytes(), {}), "stack underflow");
  PickleWriter memo;
  memo.proto().byte('h').byte(7).stop();
  expect_error(build_checkpoint("ck", memo.bytes(), {}), "memo entry 7 is not defined");
  PickleWriter no_stop;
  no_stop.proto().empty_dict();
  expect_error(build_checkpoint("ck", no_stop.bytes(), {}), "data ends unexpectedly");
  PickleWriter long_string;
  long_string.proto().op('X').byte(0xff).byte(0xff).byte(0xff).byte(0x7f).stop();
  expect_error(build_checkpoint("ck", long_string.bytes(), {}), "data ends unexpectedly");
  PickleWriter bad_pid;
  bad_pid.proto().unicode("x").binpersid().stop();
  expect_error(build_checkpoint("ck", bad_pid.bytes(), {}), "persistent id is not ('storage'");
  PickleWriter bad_tensor;
  bad_tensor.proto().global("torch._utils", "_rebuild_tensor_v2").mark().integer(1).integer(0).tuple().reduce().stop();
  expect_error(build_checkpoint("ck", bad_tensor.bytes(), {}), "_rebuild_tensor needs");
  PickleWriter two;
  two.proto().none().none().stop();
  expect_error(build_checkpoint("ck", two.bytes(), {}), "STOP with 2 values on the stack");
  PickleWriter list_root;
  list_root.proto().empty_list().stop();
  expect_error(build_checkpoint("ck", list_root.bytes(), {}), "the top level of the checkpoint is list, not a dict");
  PickleWriter int_key;
  int_key.proto().empty_dict().integer(3).none().setitem().stop();
  expect_error(build_checkpoint("ck", int_key.bytes(), {}), "state dict (top level) has a key of type int");
}

TEST(ConvertBadInput, ArchiveProblems) {
  expect_error(build_zip({{"ck/notdata.pkl", "x"}}), "no <root>/data.pkl entry");
  expect_error(build_zip({{"a/data.pkl", one_tensor_pickle()}, {"b/data.pkl", one_tensor_pickle()}}),
               "more than one <root>/data.pkl");
  expect_error(build_zip({{"ck/data.pkl", one_tensor_pickle(), 8}}), "is compressed (method 8)");
  // A flipped byte in a storage is caught by its CRC when it is read.
  std::string corrupt = build_checkpoint("ck", one_tensor_pickle(), {{"0", kFourFloats}});
  const size_t at = corrupt.find(kFourFloats);
  corrupt[at + 5] ^= 0x40;
  expect_error(corrupt, "entry 'ck/data/0' is corrupt (CRC-32 mismatch)");
  std::string big_endian = build_zip({{"ck/data.pkl", one_tensor_pickle()}, {"ck/byteorder", "big"}, {"ck/data/0", kFourFloats}});
  expect_error(big_endian, "byte order 'big' is not supported");
}

TEST(ConvertBadInput, OpaqueDataInsideCheckpointsIsKept) {
  // numpy scalar, set and bytes outside the state dict: kept opaque, conversion goes on.
  PickleWriter p;
  p.proto().empty_dict().mark();
  p.unicode("model").empty_dict().unicode("w").tensor("0", 4, 0, {4}, {1}).setitem();
  p.unicode("metric").global("numpy.core.multiarray", "scalar").mark().none().unicode("abc").tuple().reduce();
  p.unicode("tags").global("builtins", "set").mark().empty_list().tuple().reduce();
  p.unicode("big").byte(0x8a).byte(9);
  for (int i = 0; i < 9; ++i) p.byte(1);
  p.setitems().stop();
  const std::string bytes = build_checkpoint("ck", p.bytes(), {{"0", kFourFloats}});
  EXPECT_EQ(load_error(bytes), "");
  TorchCheckpoint ckpt = TorchCheckpoint::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "ok.pt");
  EXPECT_EQ(ckpt.root().get("metric")->text, "numpy.core.multiarray.scalar");
  EXPECT_TRUE(ckpt.root().get("big")->is(PyValue::Type::BigInt));
  EXPECT_EQ(select_state_dict(ckpt).source, "model");
}

}  // namespace
}  // namespace longstream::convert
