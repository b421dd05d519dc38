#pragma once
// Real network stream servers for the live-source tests, started by the test on
// 127.0.0.1 and stopped by it (destructors):
//   RtspServer: GStreamer's RTSP server (tests/support/rtsp_test_server.py), H.264 over
//     RTP from a videotestsrc at rtsp://127.0.0.1:PORT/x;
//   UdpTsSender: ffmpeg sending an MPEG-TS test pattern to udp://127.0.0.1:PORT.
// missing_*() say what is not installed (empty: all there); REQUIRE_STREAM_TOOL skips a
// test on a machine without them, and fails it under CI=true.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <regex>
#include <stdexcept>
#include <string>
#include <thread>

#include "tests/support/cli_process.hpp"

namespace longstream::testing {

#define REQUIRE_STREAM_TOOL(missing)                                                        \
  do {                                                                                      \
    const std::string why_missing = (missing);                                              \
    if (!why_missing.empty()) {                                                             \
      const char* ci = std::getenv("CI");                                                   \
      if (ci && std::string(ci) == "true") FAIL() << why_missing << " (CI=true)";           \
      GTEST_SKIP() << why_missing;                                                          \
    }                                                                                       \
  } while (0)

inline std::string rtsp_server_script() { return std::string(LONGSTREAM_SOURCE_DIR) + "/tests/support/rtsp_test_server.py"; }

// Empty when rtsp_test_server.py can serve here, else what is missing.
inline std::string missing_rtsp_server(const std::string& dir) {
  if (!std::filesystem::exists("/usr/bin/python3")) return "/usr/bin/python3 is not installed";
  const std::string sub = dir + "/rtsp_check";
  std::filesystem::create_directories(sub);
  CliProcess p("/usr/bin/python3", {rtsp_server_script(), "--check"}, sub);
  if (p.wait(std::chrono::seconds(60)) == 0) return "";
  return "the RTSP test server cannot run: " + p.err();
}

inline std::string missing_ffmpeg() {
  return std::filesystem::exists("/usr/bin/ffmpeg") ? "" : "ffmpeg is not installed (Debian package ffmpeg)";
}

// A port that was free a moment ago (bound, noted, released): for servers that must be
// told their port in advance.
inline int free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0)
    throw std::runtime_error("cannot bind a UDP socket on 127.0.0.1");
  socklen_t len = sizeof addr;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  ::close(fd);
  return ntohs(addr.sin_port);
}

class RtspServer {
 public:
  // port 0: a free one. Returns once the server listens (throws if it does not in 60 s).
  RtspServer(const std::string& dir, int port = 0) {
    static int instance = 0;
    const std::string sub = dir + "/rtsp_server_" + std::to_string(instance++);
    std::filesystem::create_directories(sub);
    process_ = std::make_unique<CliProcess>("/usr/bin/python3",
                                            std::vector<std::string>{rtsp_server_script(), "--port", std::to_string(port)},
                                            sub);
    const std::regex printed(R"(PORT (\d+))");
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < end && process_->running()) {
      std::smatch m;
      const std::string out = process_->out();
      if (std::regex_search(out, m, printed)) {
        port_ = std::stoi(m[1].str());
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    throw std::runtime_error("the RTSP test server did not start: " + process_->err());
  }
  ~RtspServer() { stop(); }
  RtspServer(const RtspServer&) = delete;
  RtspServer& operator=(const RtspServer&) = delete;

  // Ends the server (SIGTERM, then waits): its clients' stream stops.
  void stop() {
    if (!process_) return;
    process_->signal(SIGTERM);
    process_->wait(std::chrono::seconds(20));
    process_.reset();  // kills it if it still runs
  }
  int port() const { return port_; }
  std::string url() const { return "rtsp://127.0.0.1:" + std::to_string(port_) + "/x"; }

 private:
  std::unique_ptr<CliProcess> process_;
  int port_ = 0;
};

// ffmpeg sending MPEG-2 video in MPEG-TS at real-time rate to udp://127.0.0.1:port until
// destroyed (a keyframe every 5 frames: a receiver joining mid-stream decodes at once).
class UdpTsSender {
 public:
  UdpTsSender(const std::string& dir, int port) : port_(port) {
    const std::string sub = dir + "/udp_sender";
    std::filesystem::create_directories(sub);
    process_ = std::make_unique<CliProcess>(
        "/usr/bin/ffmpeg",
        std::vector<std::string>{"-nostdin", "-loglevel", "error", "-re", "-f", "lavfi", "-i",
                                 "testsrc=size=112x84:rate=15", "-t", "600", "-c:v", "mpeg2video", "-g", "5", "-f",
                                 "mpegts", "udp://127.0.0.1:" + std::to_string(port) + "?pkt_size=1316"},
        sub);
  }
  std::string url() const { return "udp://127.0.0.1:" + std::to_string(port_); }
  bool running() { return process_->running(); }
  std::string err() const { return process_->err(); }

 private:
  int port_;
  std::unique_ptr<CliProcess> process_;  // killed when destroyed
};

}  // namespace longstream::testing
