#include "cli/dataset/sequence_claim.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace longstream::cli {

namespace {

std::string this_host() {
  char name[256] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return "unknown";
  return name;
}

// The Slurm job this process runs in: "7_2" for task 2 of array job 7, else the job id.
std::string slurm_job() {
  const char* array = std::getenv("SLURM_ARRAY_JOB_ID");
  const char* task = std::getenv("SLURM_ARRAY_TASK_ID");
  if (array && task) return std::string(array) + "_" + task;
  const char* job = std::getenv("SLURM_JOB_ID");
  return job ? job : "";
}

// `call` makes the text unique to one claim: file systems reuse a removed file's inode number
// at once, so the inode alone does not tell our claim from a newer one.
std::string holder_text(unsigned call) {
  std::ostringstream s;
  s << "host=" << this_host() << "\npid=" << ::getpid() << "\nsince=" << static_cast<long long>(std::time(nullptr))
    << "\njob=" << slurm_job() << "\nclaim=" << call << "\n";
  return s.str();
}

ClaimHolder parse_holder(const std::string& text) {
  ClaimHolder h;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const size_t eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    if (key == "host") h.host = value;
    if (key == "pid") h.pid = std::strtol(value.c_str(), nullptr, 10);
    if (key == "since") h.since = std::strtoll(value.c_str(), nullptr, 10);
    if (key == "job") h.job = value;
  }
  return h;
}

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error("cannot " + what + " " + path + ": " + std::strerror(errno));
}

struct Linked {
  bool made = false;
  FileIdentity id;
};

// Writes our holder text into a private file and hard-links it onto `path`: made for one
// caller only. Distinct private names per host, process and call (threads included).
Linked link_claim(const std::string& path) {
  static std::atomic<unsigned> calls{0};
  const unsigned call = calls.fetch_add(1);
  const std::string tmp =
      path + "." + this_host() + "." + std::to_string(::getpid()) + "." + std::to_string(call) + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) fail("write the claim", tmp);
  const std::string text = holder_text(call);
  const bool written = ::write(fd, text.data(), text.size()) == ssize_t(text.size()) && ::fsync(fd) == 0;
  struct stat st {};
  const bool stated = ::fstat(fd, &st) == 0;
  ::close(fd);
  if (!written || !stated) {
    const int err = errno;
    ::unlink(tmp.c_str());
    errno = err;
    fail("write the claim", tmp);
  }
  Linked l{false, FileIdentity{st.st_dev, st.st_ino, text}};
  if (::link(tmp.c_str(), path.c_str()) == 0) {
    l.made = true;
  } else {
    const int err = errno;
    struct stat after {};
    // NFS: the link may be made and only its reply lost; then the private file has two names.
    if (::stat(tmp.c_str(), &after) == 0 && after.st_nlink == 2) {
      l.made = true;
    } else if (err != EEXIST) {
      ::unlink(tmp.c_str());
      errno = err;
      fail("claim", path);
    }
  }
  ::unlink(tmp.c_str());
  return l;
}

struct Existing {
  bool exists = false;
  ClaimHolder holder;
  struct stat st {};
  std::string text;
  FileIdentity id() const { return FileIdentity{st.st_dev, st.st_ino, text}; }
};

Existing read_claim(const std::string& path) {
  Existing e;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENOENT) return e;
    fail("read the claim", path);
  }
  e.exists = ::fstat(fd, &e.st) == 0;
  std::string text(4096, '\0');
  const ssize_t n = ::read(fd, text.data(), text.size());
  ::close(fd);
  text.resize(n > 0 ? size_t(n) : 0);
  e.holder = parse_holder(text);
  e.text = std::move(text);
  return e;
}

// Why the claim is stale, or "" while its holder may be alive.
std::string stale_reason(const Existing& e, double stale_after_s) {
  if (e.holder.host == this_host() && e.holder.pid > 0 && ::kill(pid_t(e.holder.pid), 0) != 0 && errno == ESRCH)
    return "its process " + std::to_string(e.holder.pid) + " on this host is gone";
  const double age = double(std::time(nullptr)) - double(e.st.st_mtim.tv_sec);
  if (age > stale_after_s) return "not refreshed for " + std::to_string(static_cast<long long>(age)) + " s";
  return "";
}

}  // namespace

bool FileIdentity::matches(const std::string& path) const {
  try {  // (also from a destructor: an unreadable file is simply not ours)
    const Existing now = read_claim(path);
    return now.exists && now.id() == *this;
  } catch (const std::runtime_error&) {
    return false;
  }
}

void FileIdentity::remove_if_at(const std::string& path) const {
  if (matches(path)) ::unlink(path.c_str());
}

std::string ClaimHolder::describe() const {
  std::string s = "host " + (host.empty() ? std::string("?") : host) + " pid " + std::to_string(pid);
  if (!job.empty()) s += " (Slurm job " + job + ")";
  const std::time_t t = std::time_t(since);
  std::tm tm {};
  char when[32] = {};
  if (since > 0 && ::gmtime_r(&t, &tm) && std::strftime(when, sizeof when, "%Y-%m-%d %H:%M:%S UTC", &tm))
    s += std::string(" since ") + when;
  return s;
}

void SequenceClaim::refresh() const {
  if (!released_ && id_.matches(path_)) ::utimensat(AT_FDCWD, path_.c_str(), nullptr, 0);
}

void SequenceClaim::release() {
  if (released_) return;
  released_ = true;
  id_.remove_if_at(path_);
}

ClaimAttempt try_claim(const std::string& path, double stale_after_s) {
  ClaimAttempt a;
  // Few rounds: a claim released between our link and our read is simply tried again.
  for (int round = 0; round < 3; ++round) {
    if (const Linked l = link_claim(path); l.made) {
      a.claim = std::make_unique<SequenceClaim>(path, l.id);
      return a;
    }
    const Existing e = read_claim(path);
    if (!e.exists) continue;
    a.holder = e.holder;
    const std::string reason = stale_reason(e, stale_after_s);
    if (reason.empty()) return a;
    // Stale: only the holder of the takeover lock may remove it, and only the very file it
    // judged stale, judged again under the lock.
    const std::string lock_path = path + ".takeover";
    const Linked lock = link_claim(lock_path);
    if (!lock.made) {
      const Existing other = read_claim(lock_path);  // a taker that died in its few milliseconds
      if (other.exists && !stale_reason(other, stale_after_s).empty()) other.id().remove_if_at(lock_path);
      return a;  // tried again on a later attempt
    }
    const Existing again = read_claim(path);
    if (again.exists && again.id() == e.id() && !stale_reason(again, stale_after_s).empty())
      again.id().remove_if_at(path);
    const Linked taken = link_claim(path);
    lock.id.remove_if_at(lock_path);
    if (taken.made) {
      a.claim = std::make_unique<SequenceClaim>(path, taken.id);
      a.took_over = reason;
      return a;
    }
    a.holder = read_claim(path).holder;
    return a;
  }
  return a;
}

std::string claim_path(const std::string& out_root, const std::string& name) {
  return (std::filesystem::path(out_root) / "logs" / (name + ".claim")).string();
}

}  // namespace longstream::cli
