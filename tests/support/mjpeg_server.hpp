#pragma once
// A live network source without hardware: an MJPEG-over-HTTP server on 127.0.0.1 (an
// ephemeral port) that sends JPEG frames as multipart/x-mixed-replace at a fixed real-time
// rate, as IP cameras and `ffmpeg -f mpjpeg -listen 1` do. It serves one client at a time,
// each from frame 0, until `frames` were sent (then closes: the stream ends), optionally
// going silent instead (a stalled stream) or cutting the connection in the middle of a
// frame (a source that dies). Stops and joins in its destructor; a new server on port()
// is the same source restarted.
//
//   MjpegServer server({.fps = 60, .frames = 0});   // 0 = stream until stopped
//   run("--input " + server.url());
#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace longstream::testing {

struct MjpegServerOptions {
  double fps = 30;
  size_t frames = 0;           // frames per connection; 0 = until the server stops
  bool stall_at_end = false;   // after `frames`: keep the connection open and send nothing
                               // (until the client closes it; then serve the next client)
  bool cut_mid_frame = false;  // after `frames`: send half of one more frame, then close
  int width = 70, height = 56;
  int port = 0;                // 0: an ephemeral port; else this one (a server restarted on the same port)
};

class MjpegServer {
 public:
  explicit MjpegServer(MjpegServerOptions o) : o_(o) {
    // CLOEXEC: a process the test starts must not inherit the listener (it would keep the
    // port, and accept connections into its queue, after this server stopped).
    listen_fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (listen_fd_ < 0) throw std::runtime_error("socket() failed");
    int one = 1;
    ::setsockopt(listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    addr.sin_port = htons(uint16_t(o.port));
    if (::bind(listen_fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listen_fd_, 4) != 0)
      throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(o.port) + ": " + std::strerror(errno));
    socklen_t len = sizeof addr;
    ::getsockname(listen_fd_, reinterpret_cast<sockaddr*>(&addr), &len);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] { serve(); });
  }
  ~MjpegServer() {
    stop_ = true;
    thread_.join();
    ::close(listen_fd_);
  }
  MjpegServer(const MjpegServer&) = delete;
  MjpegServer& operator=(const MjpegServer&) = delete;

  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/stream.mjpg"; }
  int port() const { return port_; }
  size_t frames_sent() const { return sent_; }  // complete frames, all connections
  int connections() const { return connections_; }

  // The test pattern of frame n (a moving gradient the tiny model can run on).
  static cv::Mat pattern(size_t n, int w, int h) {
    cv::Mat img(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        img.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(128 + 100 * std::sin(0.2 * x + 0.3 * double(n))),
                                            uint8_t(128 + 90 * std::cos(0.15 * y - 0.2 * double(n))),
                                            uint8_t((x * 3 + y * 2 + int(n) * 7) % 256));
    return img;
  }

 private:
  bool send_all(int fd, const char* data, size_t size) {
    while (size > 0) {
      const ssize_t n = ::send(fd, data, size, MSG_NOSIGNAL);
      if (n <= 0) return false;
      data += n;
      size -= size_t(n);
    }
    return true;
  }
  bool send_text(int fd, const std::string& s) { return send_all(fd, s.data(), s.size()); }

  // Waits for a client or the stop flag.
  int accept_client() {
    while (!stop_) {
      pollfd p{listen_fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) > 0) return ::accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    }
    return -1;
  }

  void sleep_polling(std::chrono::steady_clock::time_point until) {
    while (!stop_ && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }

  // Silent, the connection open, until the client closes it (or the server stops).
  void wait_until_client_leaves(int fd) {
    char buf[256];
    while (!stop_) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 20) > 0 && ::recv(fd, buf, sizeof buf, 0) <= 0) return;
    }
  }

  void serve_client(int fd) {
    // Read (and ignore) the request head.
    char buf[4096];
    std::string request;
    while (!stop_ && request.find("\r\n\r\n") == std::string::npos) {
      pollfd p{fd, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
      if (n <= 0) return;
      request.append(buf, size_t(n));
    }
    if (!send_text(fd, "HTTP/1.0 200 OK\r\nCache-Control: no-cache\r\nConnection: close\r\n"
                       "Content-Type: multipart/x-mixed-replace;boundary=frame\r\n\r\n"))
      return;
    const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / o_.fps));
    auto next = std::chrono::steady_clock::now();
    for (size_t n = 0; !stop_ && (o_.frames == 0 || n <= o_.frames); ++n) {
      std::vector<uchar> jpeg;
      cv::imencode(".jpg", pattern(n, o_.width, o_.height), jpeg, {cv::IMWRITE_JPEG_QUALITY, 95});
      const std::string head = "--frame\r\nContent-Type: image/jpeg\r\nContent-Length: " +
                               std::to_string(jpeg.size()) + "\r\n\r\n";
      if (o_.frames && n == o_.frames) {  // one past the last frame
        if (o_.cut_mid_frame) {
          send_text(fd, head);
          send_all(fd, reinterpret_cast<const char*>(jpeg.data()), jpeg.size() / 2);
        } else if (o_.stall_at_end) {
          wait_until_client_leaves(fd);
        }
        break;
      }
      sleep_polling(next);
      next += period;
      if (!send_text(fd, head) || !send_all(fd, reinterpret_cast<const char*>(jpeg.data()), jpeg.size()) ||
          !send_text(fd, "\r\n"))
        return;
      ++sent_;
    }
  }

  void serve() {
    while (!stop_) {
      const int fd = accept_client();
      if (fd < 0) continue;
      ++connections_;
      serve_client(fd);
      ::shutdown(fd, SHUT_RDWR);
      ::close(fd);
    }
  }

  MjpegServerOptions o_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<size_t> sent_{0};
  std::atomic<int> connections_{0};
  std::thread thread_;
};

}  // namespace longstream::testing
