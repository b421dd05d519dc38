#pragma once
// The merged point cloud (points/<branch>_full.{ply,npy}) collected frame by frame with
// bounded memory, selecting the same points as the official export: points below a
// confidence threshold, masked or not finite are dropped; up to `budget` points the
// result is the concatenation in frame order; above it, NumPy's
// default_rng(seed).choice(n, budget, replace=False) of the concatenation, in that order.
// Once more than `budget` points were offered they go to a spill file (15 bytes a
// point, 23 with origins) instead of memory; select() picks the chosen ones from it and
// removes it. With track_origins each point remembers the frame and pixel it came from
// (the COLMAP export's tracks).
//
// Live streams have no end to wait for and must not fill the disk: with
// MergedSelection::Reservoir the cloud keeps a uniform random sample of `budget` points
// of everything offered (reservoir sampling, seeded), in memory only, written in the
// order the points came. Up to `budget` points both selections keep all of them.
//
// save()/restore() are a checkpoint of the cloud (docs/outputs.md, "Resuming a run"): the
// official selection moves what it holds in memory to the spill file at its first save, so
// the state is the spill file's length (restore cuts the file back to it); the reservoir's
// state is its sample and its generator. A cloud that was saved keeps its spill file when
// it is dropped unfinished (the checkpoint needs it); select() removes it as always.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <istream>
#include <ostream>
#include <random>
#include <span>
#include <string>
#include <vector>

namespace longstream::io {

enum class MergedSelection { Official, Reservoir };

class MergedPointCloud {
 public:
  MergedPointCloud(size_t budget, float min_confidence, uint64_t seed, std::string spill_path,
                   MergedSelection selection = MergedSelection::Official, bool track_origins = false);
  ~MergedPointCloud();
  MergedPointCloud(const MergedPointCloud&) = delete;
  MergedPointCloud& operator=(const MergedPointCloud&) = delete;

  // xyz: N*3; rgb: N*3 or empty; conf: N or empty (no threshold); keep: N or empty
  // (0 = drop, e.g. sky). `frame` is recorded as the origin of each point (with the
  // pixel, its index in the frame) when origins are tracked.
  void add(std::span<const float> xyz, std::span<const uint8_t> rgb, std::span<const float> conf,
           std::span<const uint8_t> keep, uint32_t frame = 0);

  uint64_t offered() const { return offered_; }  // points that passed the filters
  size_t size() const { return size_t(std::min<uint64_t>(offered_, budget_)); }  // points written

  // Makes the selection (reads the spill file back, removes it); idempotent. Then the
  // chosen points are xyz() (N*3), rgb() (N*3) and origins() (N, with track_origins).
  void select();
  struct Origin {
    uint32_t frame, pixel;
  };
  const std::vector<float>& xyz() const { return xyz_; }
  const std::vector<uint8_t>& rgb() const { return rgb_; }
  const std::vector<Origin>& origins() const { return origins_; }
  bool has_colour() const { return has_colour_; }

  // select(), then writes <stem>.ply and <stem>.npy (N x 3 float32), N = min(offered, budget).
  void write(const std::string& stem);

  // Before select(). restore() is called on a cloud constructed as the saved one was.
  void save(std::ostream& state);
  void restore(std::istream& state);

 private:
  void append(const float* p, const uint8_t* c, Origin o);
  void sample(const float* p, const uint8_t* c, Origin o);  // reservoir step for the offered_-th point
  size_t record_size() const { return track_origins_ ? 23 : 15; }
  void spill_memory();
  void close_spill();

  size_t budget_;
  float min_conf_;
  uint64_t seed_;
  std::string spill_path_;
  std::FILE* spill_ = nullptr;
  uint64_t offered_ = 0;
  bool has_colour_ = true;
  std::vector<float> xyz_;     // in memory while offered <= budget
  std::vector<uint8_t> rgb_;
  std::vector<Origin> origins_;
  bool track_origins_ = false;
  bool selected_ = false;
  bool saved_ = false;  // a checkpoint refers to the spill file
  MergedSelection selection_;
  std::mt19937_64 reservoir_rng_;
  std::vector<uint64_t> arrival_;  // reservoir: each kept point's position among those offered
};

}  // namespace longstream::io
