#pragma once
// Debian's chromium, headless with WebGL on SwiftShader (--headless=new --use-angle=swiftshader
// --enable-unsafe-swiftshader, --no-sandbox when root), a fresh --user-data-dir removed afterwards,
// killed at the timeout.
//
//   auto run = chromium_dump_dom("http://127.0.0.1:1234/", 60s, {"--virtual-time-budget=20000"});
//   auto shot = chromium_screenshot(url, "shot.png", 800, 600, 60s);
// The browser runs in its own process group, so the timeout kills its helpers too.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace longstream::test {

struct ChromiumRun {
  int exit_code = -1;
  bool timed_out = false;
  std::string dom;
  std::string log;
};

inline std::filesystem::path chromium_path() {
  for (const char* p : {"/usr/bin/chromium", "/usr/lib/chromium/chromium"})
    if (std::filesystem::exists(p)) return p;
  return {};
}

namespace chromium_detail {

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs chromium with the common flags, `flags` and `url`; stdout becomes `dom`.
inline ChromiumRun run(const std::vector<std::string>& flags, const std::string& url, std::chrono::milliseconds timeout) {
  ChromiumRun result;
  const auto exe = chromium_path();
  if (exe.empty()) {
    result.log = "chromium is not installed (Debian package chromium)";
    return result;
  }
  std::string tmpl = (std::filesystem::temp_directory_path() / "longstream-chromium-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) {
    result.log = "cannot create a temporary profile folder";
    return result;
  }
  const std::filesystem::path profile = tmpl;
  const auto out = profile / "stdout.txt", err = profile / "stderr.txt";
  std::vector<std::string> args{exe.string(),
                                "--headless=new",
                                "--use-angle=swiftshader",
                                "--enable-unsafe-swiftshader",
                                "--user-data-dir=" + (profile / "profile").string(),
                                "--no-first-run",
                                "--no-default-browser-check",
                                "--disable-extensions",
                                "--disable-background-networking",
                                "--disable-component-update",
                                "--disable-sync",
                                "--mute-audio",
                                "--hide-scrollbars"};
  if (::geteuid() == 0) args.push_back("--no-sandbox");
  args.insert(args.end(), flags.begin(), flags.end());
  args.push_back(url);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  pid_t pid = -1;
  const int rc = ::posix_spawn(&pid, argv[0], &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    result.log = "cannot start " + exe.string();
    std::filesystem::remove_all(profile);
    return result;
  }
  const auto end = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  bool exited = false;
  while (!exited) {
    const pid_t w = ::waitpid(pid, &status, WNOHANG);
    if (w == pid) {
      exited = true;
      break;
    }
    if (std::chrono::steady_clock::now() >= end) {
      result.timed_out = true;
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Helpers left in the group (zygotes, GPU process) go with the profile.
  ::kill(-pid, SIGKILL);
  if (exited) result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.dom = slurp(out);
  result.log = slurp(err);
  std::error_code ec;
  std::filesystem::remove_all(profile, ec);
  return result;
}

}  // namespace chromium_detail

inline ChromiumRun chromium_dump_dom(const std::string& url, std::chrono::milliseconds timeout,
                                     const std::vector<std::string>& extra_flags = {}) {
  std::vector<std::string> flags{"--dump-dom"};
  flags.insert(flags.end(), extra_flags.begin(), extra_flags.end());
  return chromium_detail::run(flags, url, timeout);
}

inline ChromiumRun chromium_screenshot(const std::string& url, const std::filesystem::path& png, int width, int height,
                                       std::chrono::milliseconds timeout,
                                       const std::vector<std::string>& extra_flags = {}) {
  std::vector<std::string> flags{"--screenshot=" + std::filesystem::absolute(png).string(),
                                 "--window-size=" + std::to_string(width) + "," + std::to_string(height)};
  flags.insert(flags.end(), extra_flags.begin(), extra_flags.end());
  return chromium_detail::run(flags, url, timeout);
}

}  // namespace longstream::test
