#pragma once
// The viewer's HTTP server (Debian's cpp-httplib, its own thread pool): the embedded page,
// three.js from libjs-three, and the scene's endpoints, nothing else:
//   GET /  /viewer.js  /viewer.css  /three/three.min.js  /three/OrbitControls.js
//   GET /api/scene                          JSON (Scene::describe)
//   GET /api/points?branch=point_head|dpt_unproj&frame=all|N&budget=N&min_conf=C
//                                           binary (encode_points in scene.hpp)
//   GET /api/frame/N/rgb.png, /api/frame/N/depth.png
//   GET /api/events[?max=N]                 server-sent events (live scenes only; N: end
//                                           the stream after N frame events)
// Any other path is 404; a path with "..", "//", a backslash or characters outside
// [A-Za-z0-9/._-] (after percent-decoding) is 400; other methods 405; on a loopback address a
// Host header naming another host is 403 (DNS rebinding). Each events client has its own
// thread that sends the newest state when it changes, so a slow client misses events and
// never holds up the run; at most kMaxEventClients at once (503 beyond).
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "cli/viewer/host_header.hpp"
#include "cli/viewer/scene.hpp"
#include "cli/viewer/three_js.hpp"

namespace httplib {
class Server;
}

namespace longstream::cli::viewer {

struct ServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;  // 0: an ephemeral port
};

class ViewerServer {
 public:
  static constexpr int kMaxEventClients = 8;

  // Binds and starts serving; throws std::runtime_error (one line) when it cannot bind.
  ViewerServer(std::shared_ptr<const Scene> scene, ThreeJs three, const ServerOptions& options);
  ~ViewerServer();  // stop()
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  int port() const { return port_; }
  std::string url() const;  // http://HOST:PORT/
  // Ends the events streams and stops serving; returns when the server's threads are done.
  void stop();

 private:
  void routes();
  std::shared_ptr<const Scene> scene_;
  ThreeJs three_;
  std::string host_;
  int port_ = 0;
  std::unique_ptr<httplib::Server> server_;
  std::thread thread_;
  std::shared_ptr<std::atomic<int>> event_clients_;
  std::shared_ptr<std::atomic<bool>> stopping_;
};

}  // namespace longstream::cli::viewer
