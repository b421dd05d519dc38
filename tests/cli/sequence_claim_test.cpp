// The per-sequence claim files of `run --dataset` (cli/dataset/sequence_claim.hpp): one
// holder at a time, also among racing processes; stale claims (dead process on this host,
// not refreshed for the stale time on another) taken over; a live one never; release
// removes only our own file.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <vector>

#include "cli/dataset/sequence_claim.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/golden.hpp"

namespace {

namespace fs = std::filesystem;
using longstream::cli::try_claim;

std::string host() {
  char name[256] = {};
  gethostname(name, sizeof name - 1);
  return name;
}

void write_claim(const std::string& path, const std::string& host_name, long pid) {
  std::ofstream(path) << "host=" << host_name << "\npid=" << pid << "\nsince=1797874371\njob=7_2\n";
}

void age(const std::string& path, int seconds) {
  const auto t = fs::last_write_time(path) - std::chrono::seconds(seconds);
  fs::last_write_time(path, t);
}

// A pid that was ours and is gone (reaped).
pid_t dead_pid() {
  const pid_t pid = fork();
  if (pid == 0) _exit(0);
  waitpid(pid, nullptr, 0);
  return pid;
}

TEST(SequenceClaim, OneHolderAtATimeAndReleaseFreesIt) {
  const std::string dir = longstream::testing::temp_dir("claim_basic");
  const std::string path = dir + "/a.claim";
  auto first = try_claim(path, 600);
  ASSERT_TRUE(first.claim);
  EXPECT_TRUE(first.took_over.empty());
  const std::string text = longstream::testing::read_text(path);
  EXPECT_NE(text.find("host=" + host() + "\n"), std::string::npos) << text;
  EXPECT_NE(text.find("pid=" + std::to_string(getpid()) + "\n"), std::string::npos) << text;

  auto second = try_claim(path, 600);  // held by a live process (this one)
  EXPECT_FALSE(second.claim);
  EXPECT_EQ(second.holder.pid, getpid());
  EXPECT_NE(second.holder.describe().find("pid " + std::to_string(getpid())), std::string::npos);

  first.claim.reset();  // released
  EXPECT_FALSE(fs::exists(path));
  auto third = try_claim(path, 600);
  EXPECT_TRUE(third.claim);
  // No private files are left beside the claim.
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
}

TEST(SequenceClaim, StaleClaimsAreTakenOverLiveOnesNever) {
  const std::string dir = longstream::testing::temp_dir("claim_stale");
  // This host, its process gone: stale at once.
  write_claim(dir + "/dead.claim", host(), dead_pid());
  auto a = try_claim(dir + "/dead.claim", 600);
  ASSERT_TRUE(a.claim);
  EXPECT_NE(a.took_over.find("on this host is gone"), std::string::npos) << a.took_over;
  EXPECT_EQ(a.holder.job, "7_2");
  EXPECT_NE(longstream::testing::read_text(dir + "/dead.claim").find("pid=" + std::to_string(getpid())),
            std::string::npos);

  // Another host: alive while refreshed within the stale time, whatever its pid.
  write_claim(dir + "/other.claim", "elsewhere.example", 1);
  age(dir + "/other.claim", 100);
  auto b = try_claim(dir + "/other.claim", 600);
  EXPECT_FALSE(b.claim);
  EXPECT_EQ(b.holder.host, "elsewhere.example");
  age(dir + "/other.claim", 600);  // now 700 s without a heartbeat
  b = try_claim(dir + "/other.claim", 600);
  ASSERT_TRUE(b.claim);
  EXPECT_NE(b.took_over.find("not refreshed for"), std::string::npos) << b.took_over;

  // This host, a live process (pid 1 always lives).
  write_claim(dir + "/live.claim", host(), 1);
  EXPECT_FALSE(try_claim(dir + "/live.claim", 600).claim);

  // A taker that died while holding the takeover lock: its lock is cleared, the claim taken
  // on the next attempt.
  write_claim(dir + "/locked.claim", host(), dead_pid());
  write_claim(dir + "/locked.claim.takeover", host(), dead_pid());
  EXPECT_FALSE(try_claim(dir + "/locked.claim", 600).claim);
  EXPECT_FALSE(fs::exists(dir + "/locked.claim.takeover"));
  EXPECT_TRUE(try_claim(dir + "/locked.claim", 600).claim);
}

TEST(SequenceClaim, HeartbeatAndReleaseTouchOnlyOurOwnFile) {
  const std::string dir = longstream::testing::temp_dir("claim_heartbeat");
  const std::string path = dir + "/a.claim";
  auto mine = try_claim(path, 600);
  ASSERT_TRUE(mine.claim);
  age(path, 1000);
  mine.claim->refresh();
  EXPECT_LT(std::chrono::file_clock::now() - fs::last_write_time(path), std::chrono::seconds(60));

  // Taken over meanwhile (judged stale elsewhere): our release leaves the new holder's file.
  fs::remove(path);
  write_claim(path, "elsewhere.example", 42);
  mine.claim->release();
  EXPECT_NE(longstream::testing::read_text(path).find("elsewhere.example"), std::string::npos);
}

TEST(SequenceClaim, RacingProcessesGetOneClaim) {
  const std::string dir = longstream::testing::temp_dir("claim_race");
  // Eight processes start together on one claim, and again on a stale one: one winner each.
  for (const bool stale : {false, true}) {
    const std::string path = dir + (stale ? "/stale.claim" : "/fresh.claim");
    if (stale) write_claim(path, host(), dead_pid());
    int go[2];
    ASSERT_EQ(pipe(go), 0);
    std::vector<pid_t> children;
    for (int i = 0; i < 8; ++i) {
      const pid_t pid = fork();
      if (pid == 0) {
        close(go[1]);
        char c;
        (void)!read(go[0], &c, 1);  // returns at the parent's close: all start at once
        auto a = try_claim(path, 600);
        if (a.claim) usleep(500 * 1000);  // held while the others try
        _exit(a.claim ? 0 : 1);            // (exits without releasing: no destructors)
      }
      children.push_back(pid);
    }
    close(go[0]);
    close(go[1]);
    int winners = 0;
    for (pid_t pid : children) {
      int status = 0;
      waitpid(pid, &status, 0);
      ASSERT_TRUE(WIFEXITED(status));
      winners += WEXITSTATUS(status) == 0;
    }
    EXPECT_EQ(winners, 1) << (stale ? "stale" : "fresh");
  }
}

}  // namespace
