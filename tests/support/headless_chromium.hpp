#pragma once
// Debian's chromium, headless with WebGL on SwiftShader (--headless=new --use-angle=swiftshader
// --enable-unsafe-swiftshader, --no-sandbox when root), a fresh --user-data-dir removed afterwards,
// killed at the timeout.
//
//   auto r = chromium_dump_dom("file:///.../page.html", std::chrono::seconds(60),
//                              {"--allow-file-access-from-files", "--virtual-time-budget=20000"});
//   // r.dom: the page's DOM after load (and, with --virtual-time-budget, after its timers
//   // and fetches ran); r.log: chromium's standard error.
//
// The browser runs in a process group of its own; the whole group is killed when the main
// process exits or the timeout passes, so no renderer or GPU process outlives the call.
#include <fcntl.h>
#include <signal.h>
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

namespace longstream::test {

struct ChromiumRun {
  int exit_code = -1;
  bool timed_out = false;
  std::string dom;
  std::string log;
};

// Empty when not installed.
inline std::filesystem::path chromium_path() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates = {"/usr/bin/chromium"};
  if (const char* path = std::getenv("PATH")) {
    std::stringstream ss(path);
    for (std::string dir; std::getline(ss, dir, ':');)
      if (!dir.empty()) candidates.push_back(fs::path(dir) / "chromium");
  }
  for (const auto& c : candidates)
    if (::access(c.c_str(), X_OK) == 0 && fs::is_regular_file(c)) return c;
  return {};
}

namespace detail {

inline std::string read_file_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs chromium with `args` (after the common flags) and returns its exit code, standard
// output (dom) and standard error (log).
inline ChromiumRun run_chromium(const std::vector<std::string>& args, std::chrono::milliseconds timeout) {
  namespace fs = std::filesystem;
  ChromiumRun result;
  const fs::path exe = chromium_path();
  if (exe.empty()) {
    result.log = "chromium is not installed";
    return result;
  }
  std::string tmpl = (fs::temp_directory_path() / "longstream-chromium-XXXXXX").string();
  if (!::mkdtemp(tmpl.data())) {
    result.log = "cannot create a temporary folder for chromium";
    return result;
  }
  const fs::path root = tmpl;
  std::vector<std::string> argv_s = {exe.string(),
                                     "--headless=new",
                                     "--use-angle=swiftshader",
                                     "--enable-unsafe-swiftshader",
                                     "--user-data-dir=" + (root / "profile").string(),
                                     "--no-first-run",
                                     "--no-default-browser-check",
                                     "--disable-extensions",
                                     "--disable-background-networking",
                                     "--disable-dev-shm-usage"};
  if (::geteuid() == 0) argv_s.push_back("--no-sandbox");  // chromium refuses to run as root otherwise
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const fs::path out_path = root / "stdout.txt", err_path = root / "stderr.txt";

  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setpgid(0, 0);
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (in < 0 || out < 0 || err < 0) ::_exit(127);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (pid < 0) {
    result.log = "cannot fork chromium";
    fs::remove_all(root);
    return result;
  }
  ::setpgid(pid, pid);  // also here: whichever of the two runs first
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  for (;;) {
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      result.timed_out = true;
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(-pid, SIGKILL);  // helpers (renderer, GPU, crashpad) left in the group
  if (!result.timed_out && WIFEXITED(status)) result.exit_code = WEXITSTATUS(status);
  result.dom = read_file_text(out_path);
  result.log = read_file_text(err_path);
  std::error_code ec;
  fs::remove_all(root, ec);
  return result;
}

}  // namespace detail

inline ChromiumRun chromium_dump_dom(const std::string& url, std::chrono::milliseconds timeout,
                                     const std::vector<std::string>& extra_flags = {}) {
  std::vector<std::string> args = extra_flags;
  args.push_back("--dump-dom");
  args.push_back(url);
  return detail::run_chromium(args, timeout);
}

inline ChromiumRun chromium_screenshot(const std::string& url, const std::filesystem::path& png, int width, int height,
                                       std::chrono::milliseconds timeout,
                                       const std::vector<std::string>& extra_flags = {}) {
  std::vector<std::string> args = extra_flags;
  args.push_back("--screenshot=" + std::filesystem::absolute(png).string());
  args.push_back("--window-size=" + std::to_string(width) + "," + std::to_string(height));
  args.push_back(url);
  return detail::run_chromium(args, timeout);
}

}  // namespace longstream::test
