#include "io/formats/merged_point_cloud.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include <sys/stat.h>
#include <unistd.h>

#include "io/formats/file_write.hpp"
#include "io/formats/npy_file.hpp"
#include "io/formats/ply_file.hpp"
#include "io/formats/writer_state.hpp"
#include "engine/random/numpy_generator.hpp"

namespace longstream::io {

// Spill records: 3 x f32 + 3 x u8, as a PLY vertex [+ frame u32 + pixel u32].

MergedPointCloud::MergedPointCloud(size_t budget, float min_confidence, uint64_t seed, std::string spill_path,
                                   MergedSelection selection, bool track_origins)
    : budget_(budget),
      min_conf_(min_confidence),
      seed_(seed),
      spill_path_(std::move(spill_path)),
      track_origins_(track_origins),
      selection_(selection),
      reservoir_rng_(seed) {}

void MergedPointCloud::sample(const float* p, const uint8_t* c, Origin o) {
  if (offered_ < budget_) {
    xyz_.insert(xyz_.end(), p, p + 3);
    rgb_.insert(rgb_.end(), c, c + 3);
    if (track_origins_) origins_.push_back(o);
    arrival_.push_back(offered_);
    return;
  }
  // Algorithm R: the k-th point (0-based) replaces a kept one with probability budget / (k + 1).
  const uint64_t j = std::uniform_int_distribution<uint64_t>(0, offered_)(reservoir_rng_);
  if (j >= budget_) return;
  std::memcpy(&xyz_[3 * j], p, 12);
  std::memcpy(&rgb_[3 * j], c, 3);
  if (track_origins_) origins_[j] = o;
  arrival_[j] = offered_;
}

MergedPointCloud::~MergedPointCloud() {
  close_spill();
  std::error_code ec;
  if (!spill_path_.empty() && !saved_) std::filesystem::remove(spill_path_, ec);
}

void MergedPointCloud::close_spill() {
  if (spill_) std::fclose(spill_);
  spill_ = nullptr;
}

void MergedPointCloud::spill_memory() {
  spill_ = std::fopen(spill_path_.c_str(), "w+b");
  if (!spill_) throw WriteFailed(spill_path_, errno);
  for (size_t i = 0; i < xyz_.size() / 3; ++i)
    append(&xyz_[3 * i], &rgb_[3 * i], track_origins_ ? origins_[i] : Origin{0, 0});
  xyz_.clear();
  xyz_.shrink_to_fit();
  rgb_.clear();
  rgb_.shrink_to_fit();
  origins_.clear();
  origins_.shrink_to_fit();
}

void MergedPointCloud::append(const float* p, const uint8_t* c, Origin o) {
  if (!spill_) {
    xyz_.insert(xyz_.end(), p, p + 3);
    rgb_.insert(rgb_.end(), c, c + 3);
    if (track_origins_) origins_.push_back(o);
    return;
  }
  uint8_t rec[23];
  std::memcpy(rec, p, 12);
  std::memcpy(rec + 12, c, 3);
  std::memcpy(rec + 15, &o.frame, 4);
  std::memcpy(rec + 19, &o.pixel, 4);
  if (std::fwrite(rec, record_size(), 1, spill_) != 1) throw WriteFailed(spill_path_, errno);
}

void MergedPointCloud::add(std::span<const float> xyz, std::span<const uint8_t> rgb, std::span<const float> conf,
                           std::span<const uint8_t> keep, uint32_t frame) {
  if (selected_) throw std::logic_error("MergedPointCloud::add after select");
  const size_t n = xyz.size() / 3;
  if (xyz.size() % 3 || (!rgb.empty() && rgb.size() != 3 * n) || (!conf.empty() && conf.size() != n) ||
      (!keep.empty() && keep.size() != n))
    throw std::invalid_argument("MergedPointCloud::add: inconsistent array sizes");
  if (rgb.empty()) has_colour_ = false;
  const uint8_t black[3] = {0, 0, 0};
  for (size_t i = 0; i < n; ++i) {
    if (!keep.empty() && keep[i] == 0) continue;
    if (!conf.empty() && !(conf[i] >= min_conf_)) continue;
    const float* p = &xyz[3 * i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
    if (selection_ == MergedSelection::Reservoir) {
      sample(p, rgb.empty() ? black : &rgb[3 * i], Origin{frame, uint32_t(i)});
    } else {
      if (offered_ == budget_ && !spill_) spill_memory();
      append(p, rgb.empty() ? black : &rgb[3 * i], Origin{frame, uint32_t(i)});
    }
    ++offered_;
  }
}

void MergedPointCloud::select() {
  if (selected_) return;
  selected_ = true;
  if (selection_ == MergedSelection::Reservoir && offered_ > budget_) {
    // Back into the order the points came.
    std::vector<size_t> order(arrival_.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return arrival_[a] < arrival_[b]; });
    std::vector<float> xyz(xyz_.size());
    std::vector<uint8_t> rgb(rgb_.size());
    std::vector<Origin> origins(origins_.size());
    for (size_t i = 0; i < order.size(); ++i) {
      std::memcpy(&xyz[3 * i], &xyz_[3 * order[i]], 12);
      std::memcpy(&rgb[3 * i], &rgb_[3 * order[i]], 3);
      if (track_origins_) origins[i] = origins_[order[i]];
    }
    xyz_.swap(xyz);
    rgb_.swap(rgb);
    origins_.swap(origins);
  }
  if (spill_) {
    const size_t record = record_size();
    // The official selection, read from the spill file in one sequential pass (every point
    // in order when a checkpoint spilled them before the budget was reached).
    const size_t n = size();
    std::vector<int64_t> choice;
    if (offered_ > budget_) {
      choice = random::NumpyGenerator(seed_).choice_without_replacement(int64_t(offered_), int64_t(budget_));
    } else {
      choice.resize(n);
      for (size_t s = 0; s < n; ++s) choice[s] = int64_t(s);
    }
    std::vector<std::pair<int64_t, size_t>> wanted(choice.size());  // (record, output slot)
    for (size_t s = 0; s < choice.size(); ++s) wanted[s] = {choice[s], s};
    std::sort(wanted.begin(), wanted.end());
    xyz_.assign(3 * n, 0.0f);
    rgb_.assign(3 * n, 0);
    if (track_origins_) origins_.assign(n, Origin{0, 0});
    if (std::fflush(spill_) != 0 || std::fseek(spill_, 0, SEEK_SET) != 0)
      throw std::runtime_error("cannot read back " + spill_path_);
    constexpr size_t kChunk = 1 << 16;  // records per read
    std::vector<uint8_t> buf(kChunk * record);
    size_t next = 0;
    for (uint64_t base = 0; base < offered_ && next < wanted.size(); base += kChunk) {
      const size_t count = size_t(std::min<uint64_t>(kChunk, offered_ - base));
      if (std::fread(buf.data(), record, count, spill_) != count) throw std::runtime_error("cannot read back " + spill_path_);
      for (; next < wanted.size() && uint64_t(wanted[next].first) < base + count; ++next) {
        const uint8_t* rec = &buf[size_t(uint64_t(wanted[next].first) - base) * record];
        std::memcpy(&xyz_[3 * wanted[next].second], rec, 12);
        std::memcpy(&rgb_[3 * wanted[next].second], rec + 12, 3);
        if (track_origins_) {
          std::memcpy(&origins_[wanted[next].second].frame, rec + 15, 4);
          std::memcpy(&origins_[wanted[next].second].pixel, rec + 19, 4);
        }
      }
    }
    close_spill();
    std::error_code ec;
    std::filesystem::remove(spill_path_, ec);
  }
}

void MergedPointCloud::save(std::ostream& state) {
  if (selected_) throw std::logic_error("MergedPointCloud::save after select");
  StateOut out(state);
  out.tag("MPCL");
  out.put<uint8_t>(uint8_t(selection_));
  out.put<uint8_t>(track_origins_);
  out.put<uint64_t>(budget_);
  out.put<uint64_t>(offered_);
  out.put<uint8_t>(has_colour_);
  if (selection_ == MergedSelection::Reservoir) {
    out.vec(xyz_);
    out.vec(rgb_);
    out.vec(origins_);
    out.vec(arrival_);
    std::ostringstream rng;
    rng << reservoir_rng_;
    out.str(rng.str());
    return;
  }
  if (!spill_) spill_memory();
  if (std::fflush(spill_) != 0 || ::fsync(fileno(spill_)) != 0) throw WriteFailed(spill_path_, errno);
  out.put<uint64_t>(offered_ * record_size());
  saved_ = true;
}

void MergedPointCloud::restore(std::istream& state) {
  if (offered_ || selected_ || spill_) throw std::logic_error("MergedPointCloud::restore on a used cloud");
  StateIn in(state);
  in.tag("MPCL");
  const auto selection = MergedSelection(in.get<uint8_t>());
  const bool track_origins = in.get<uint8_t>() != 0;
  const uint64_t budget = in.get<uint64_t>();
  if (selection != selection_ || track_origins != track_origins_ || budget != budget_)
    throw std::runtime_error("writer state: the merged cloud was saved with another selection or budget");
  offered_ = in.get<uint64_t>();
  has_colour_ = in.get<uint8_t>() != 0;
  if (selection_ == MergedSelection::Reservoir) {
    xyz_ = in.vec<float>();
    rgb_ = in.vec<uint8_t>();
    origins_ = in.vec<Origin>();
    arrival_ = in.vec<uint64_t>();
    std::istringstream rng(in.str());
    rng >> reservoir_rng_;
    const size_t kept = size();
    if (!rng || xyz_.size() != 3 * kept || rgb_.size() != 3 * kept || arrival_.size() != kept ||
        origins_.size() != (track_origins_ ? kept : 0))
      throw std::runtime_error("writer state: a merged cloud's sample does not match its counts");
    return;
  }
  const uint64_t length = in.get<uint64_t>();
  if (length != offered_ * record_size()) throw std::runtime_error("writer state: a merged cloud's spill length does not match");
  spill_ = std::fopen(spill_path_.c_str(), "r+b");
  if (!spill_) throw std::runtime_error("cannot resume: " + spill_path_ + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fileno(spill_), &st) != 0 || uint64_t(st.st_size) < length)
    throw std::runtime_error("cannot resume: " + spill_path_ + " is shorter than the checkpoint recorded");
  // Points spilled after the checkpoint go: the resumed run offers them again.
  if (::ftruncate(fileno(spill_), off_t(length)) != 0 || std::fseek(spill_, 0, SEEK_END) != 0)
    throw WriteFailed(spill_path_, errno);
  saved_ = true;
}

void MergedPointCloud::write(const std::string& stem) {
  select();
  write_ply(stem + ".ply", xyz_, has_colour_ ? std::span<const uint8_t>(rgb_) : std::span<const uint8_t>());
  write_npy_f32(stem + ".npy", {int64_t(xyz_.size() / 3), 3}, xyz_);
}

}  // namespace longstream::io
