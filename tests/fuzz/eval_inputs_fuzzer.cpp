// Fuzzes the readers of `longstream eval`'s ground-truth files: trajectories (w2c,
// KITTI, TUM text) and point clouds (binary PLY, .npy). The first input byte picks the
// reader, the rest is the file. Each reader must return or throw std::runtime_error
// naming the file; no crash, no undefined behaviour, and no allocation that the file's
// size does not justify (a tiny file must not make it reserve gigabytes).
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "cli/outputs/npy_file.hpp"
#include "cli/outputs/ply_file.hpp"
#include "engine/eval/trajectory_files.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace longstream::fuzz {

namespace {

// The readers take paths: the input goes to one in-memory file (memfd, opened through
// /proc/self/fd) per process, rewritten for each input; a file in /tmp only if that fails.
std::string scratch_file(const uint8_t* data, size_t size) {
  static const int fd = ::memfd_create("longstream_fuzz_eval", 0);
  static const std::string path =
      fd >= 0 ? "/proc/self/fd/" + std::to_string(fd)
              : (std::filesystem::temp_directory_path() / ("longstream_fuzz_eval_" + std::to_string(::getpid()))).string();
  if (fd >= 0) {
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, data, size, 0) != static_cast<ssize_t>(size))
      throw std::logic_error("cannot write the scratch file " + path);
    return path;
  }
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) throw std::logic_error("cannot write the scratch file " + path);
  const bool ok = std::fwrite(data, 1, size, f) == size;
  std::fclose(f);
  if (!ok) throw std::logic_error("cannot write the scratch file " + path);
  return path;
}

}  // namespace

bool eval_inputs(const uint8_t* data, size_t size) {
  if (size == 0) return false;
  const uint8_t kind = data[0] % 5;
  ++data;
  --size;
  try {
    if (kind < 3) {
      const eval::TrajectoryFormat formats[3] = {eval::TrajectoryFormat::W2C, eval::TrajectoryFormat::Kitti,
                                                 eval::TrajectoryFormat::Tum};
      for (const eval::TrajectoryEntry& e : eval::read_trajectory(scratch_file(data, size), formats[kind])) {
        if (!std::isfinite(e.timestamp)) throw InvariantError("trajectory entry with a non-finite timestamp");
        for (double x : e.c2w.position)
          if (!std::isfinite(x)) throw InvariantError("trajectory entry with a non-finite position");
      }
    } else if (kind == 3) {
      const cli::PlyCloud cloud = cli::read_ply(scratch_file(data, size));
      if (cloud.xyz.size() % 3 || (!cloud.rgb.empty() && cloud.rgb.size() != cloud.xyz.size()))
        throw InvariantError("PLY cloud with inconsistent xyz/rgb sizes");
    } else {
      const cli::NpyArray a = cli::read_npy(scratch_file(data, size));
      size_t count = 1;
      for (int64_t d : a.shape) count *= static_cast<size_t>(d);
      if (count != a.values.size()) throw InvariantError("npy array whose values do not match its shape");
    }
    return true;
  } catch (const std::runtime_error&) {  // InvariantError is a logic_error: it escapes
    return false;
  }
}

}  // namespace longstream::fuzz
