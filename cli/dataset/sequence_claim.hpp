#pragma once
// One claim file per sequence (OUT_ROOT/logs/<seq>.claim), so that runs sharing an OUT_ROOT
// (overlapping shards, a second job array, a resubmitted task) never work on one sequence at
// the same time. Safe on a shared file system, NFS included: a claim is a fully written
// private file hard-linked onto the claim's name, which succeeds for one caller only (a lost
// NFS reply is told from a refusal by the private file's link count). The rules for taking
// over a stale claim are in docs/datasets.md ("Claims").
#include <sys/types.h>

#include <memory>
#include <string>
#include <utility>

namespace longstream::cli {

// What a claim file says about its holder.
struct ClaimHolder {
  std::string host;
  long pid = 0;
  long long since = 0;  // seconds since 1970, when claimed
  std::string job;      // the Slurm job (array job_task) it ran in, or ""
  std::string describe() const;  // "host vm pid 812 (Slurm job 7_2) since 2026-12-21 17:40:02 UTC"
};

// One claim file as its maker wrote it: device, inode and text (which names the claim).
struct FileIdentity {
  dev_t dev = 0;
  ino_t ino = 0;
  std::string text;
  bool operator==(const FileIdentity&) const = default;
  bool matches(const std::string& path) const;     // `path` is still this file
  void remove_if_at(const std::string& path) const;  // unlinks it only then
};

// A claim this process holds; destroying it releases it.
class SequenceClaim {
 public:
  SequenceClaim(std::string path, FileIdentity id) : path_(std::move(path)), id_(std::move(id)) {}
  SequenceClaim(const SequenceClaim&) = delete;
  SequenceClaim& operator=(const SequenceClaim&) = delete;
  ~SequenceClaim() { release(); }

  // The heartbeat: sets the file's time to now, so that other hosts see the claim alive.
  void refresh() const;
  // Removes the file, unless it is no longer ours (taken over as stale meanwhile).
  void release();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  FileIdentity id_;
  bool released_ = false;
};

struct ClaimAttempt {
  std::unique_ptr<SequenceClaim> claim;  // set when taken
  ClaimHolder holder;                    // otherwise: who holds it
  std::string took_over;                 // when taken from a stale claim: why it was stale
};

// Takes the claim at `path`, or reports its live holder. A claim is stale, and taken over,
// when its holder runs on this host and its process is gone, or when its file was not
// refreshed for `stale_after_s` seconds (any host). Throws std::runtime_error when the
// claim's folder cannot be written.
ClaimAttempt try_claim(const std::string& path, double stale_after_s);

// The claim file of sequence `name` below OUT_ROOT: beside its log, in the one folder that
// no sequence may be named after.
std::string claim_path(const std::string& out_root, const std::string& name);

}  // namespace longstream::cli
