// ZIP reading: plain and ZIP64 archives, and a sparse archive whose storage entry lies
// beyond 4 GiB (as in the released 4.4 GB checkpoint).
#include <gtest/gtest.h>

#include <filesystem>

#include "engine/convert/crc32.hpp"
#include "engine/convert/torch_checkpoint.hpp"
#include "engine/convert/zip_archive.hpp"
#include "tests/host/convert_test_archive.hpp"
#include "tests/support/golden.hpp"

namespace longstream::convert {
namespace {

using longstream::testing::build_checkpoint;
using longstream::testing::float_bytes;
using longstream::testing::PickleWriter;

std::string two_tensor_pickle() {
  // Two tensors sharing storage "0": a 2x2 view and a strided column view.
  PickleWriter p;
  p.proto().empty_dict().mark();
  p.unicode("a").tensor("0", 6, 0, {2, 2}, {2, 1});
  p.unicode("b").tensor("0", 6, 1, {3}, {2});
  p.setitems().stop();
  return p.bytes();
}

std::vector<float> read(const TorchCheckpoint& ckpt, const TensorRef& t) {
  std::vector<float> out(t.numel());
  ckpt.copy_tensor(t, weights::DType::F32, reinterpret_cast<uint8_t*>(out.data()));
  return out;
}

TEST(ConvertZip, Crc32KnownValue) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const uint8_t*>(s.data()), s.size()}), 0xcbf43926u);
  EXPECT_EQ(crc32({}), 0u);
}

TEST(ConvertZip, GoldenFixtureDirectory) {
  ZipArchive zip = ZipArchive::open(longstream::testing::golden_path("checkpoints/tiny_bare.pt"));
  EXPECT_EQ(zip.entries().size(), 1106u);  // data.pkl, 1104 storages, version
  const ZipEntry* version = zip.find("tiny_bare/version");
  ASSERT_NE(version, nullptr);
  EXPECT_NO_THROW(zip.verify_crc(*version));
  EXPECT_EQ(std::string(zip.data(*version).begin(), zip.data(*version).end()), "3\n");
}

TEST(ConvertZip, Zip64RecordsAreRead) {
  for (bool zip64 : {false, true}) {
    const std::string bytes =
        build_checkpoint("z", two_tensor_pickle(), {{"0", float_bytes({1, 2, 3, 4, 5, 6})}}, zip64);
    TorchCheckpoint ckpt = TorchCheckpoint::from_memory(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "z.pt");
    StateDict sd = select_state_dict(ckpt);
    ASSERT_EQ(sd.tensors.size(), 2u);
    EXPECT_EQ(read(ckpt, *sd.tensors[0].second), (std::vector<float>{1, 2, 3, 4})) << zip64;
    EXPECT_EQ(read(ckpt, *sd.tensors[1].second), (std::vector<float>{2, 4, 6})) << zip64;
    // Half output of the same views.
    std::vector<uint16_t> h(3);
    ckpt.copy_tensor(*sd.tensors[1].second, weights::DType::F16, reinterpret_cast<uint8_t*>(h.data()));
    EXPECT_EQ(h, (std::vector<uint16_t>{0x4000, 0x4400, 0x4600}));
  }
}

TEST(ConvertZip, EntriesBeyondFourGiB) {
  const std::string dir = longstream::testing::temp_dir("zip_4gib");
  const std::string path = dir + "/big.pt";
  const uint64_t hole = (uint64_t{1} << 32) + 12345;  // sparse: costs no disk space
  longstream::testing::write_sparse_zip(path, {{"big/data.pkl", two_tensor_pickle()}}, hole,
                                        {{"big/data/0", float_bytes({1, 2, 3, 4, 5, 6})}, {"big/version", "3\n"}});
  ASSERT_GT(std::filesystem::file_size(path), hole);
  ZipArchive zip = ZipArchive::open(path);
  const ZipEntry* storage = zip.find("big/data/0");
  ASSERT_NE(storage, nullptr);
  EXPECT_GT(storage->data_offset, uint64_t{1} << 32);
  EXPECT_EQ(zip.find("padding/hole")->size, hole);

  TorchCheckpoint ckpt = TorchCheckpoint::open(path);
  StateDict sd = select_state_dict(ckpt);
  EXPECT_EQ(read(ckpt, *sd.tensors[1].second), (std::vector<float>{2, 4, 6}));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace longstream::convert
