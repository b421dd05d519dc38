#include "cli/viewer/viewer_server.hpp"

#include <httplib.h>
#include <sys/socket.h>

#include <atomic>
#include <charconv>
#include <cmath>

#include "cli/viewer/page_assets.hpp"

namespace longstream::cli::viewer {

namespace {

bool safe_path(const std::string& path) {
  if (path.empty() || path[0] != '/') return false;
  if (path.find("..") != std::string::npos || path.find("//") != std::string::npos) return false;
  for (char c : path)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '/' || c == '.' || c == '_' || c == '-')) return false;
  return true;
}

void refuse(httplib::Response& res, int status, const std::string& message) {
  res.status = status;
  res.set_content(message + "\n", "text/plain; charset=utf-8");
}

std::string_view page_file(std::string_view name) {
  for (const auto& f : embedded_files())
    if (f.name == name) return f.bytes;
  throw std::logic_error("viewer page file missing from the build: " + std::string(name));
}

template <class T>
bool parse_number(const std::string& text, T& value) {
  const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
  return r.ec == std::errc() && r.ptr == text.data() + text.size();
}

// /api/points's parameters; the message says what is wrong.
PointQuery point_query(const httplib::Request& req) {
  PointQuery q;
  const std::string branch = req.has_param("branch") ? req.get_param_value("branch") : "point_head";
  if (branch == "point_head")
    q.branch = Branch::PointHead;
  else if (branch == "dpt_unproj")
    q.branch = Branch::DptUnproj;
  else
    throw SceneRefusal(400, "branch must be point_head or dpt_unproj");
  const std::string frame = req.has_param("frame") ? req.get_param_value("frame") : "all";
  if (frame != "all") {
    int64_t f = -1;
    if (!parse_number(frame, f) || f < 0) throw SceneRefusal(400, "frame must be all or a frame index");
    q.frame = f;
  }
  if (req.has_param("budget")) {
    size_t b = 0;
    if (!parse_number(req.get_param_value("budget"), b) || b < 1 || b > 10000000)
      throw SceneRefusal(400, "budget must be a number of points from 1 to 10000000");
    q.budget = b;
  }
  if (req.has_param("min_conf")) {
    float c = 0;
    if (!parse_number(req.get_param_value("min_conf"), c) || !std::isfinite(c) || c < 0)
      throw SceneRefusal(400, "min_conf must be a finite number >= 0");
    q.min_confidence = c;
  }
  return q;
}

}  // namespace

ViewerServer::ViewerServer(std::shared_ptr<const Scene> scene, ThreeJs three, const ServerOptions& options)
    : scene_(std::move(scene)),
      three_(std::move(three)),
      host_(options.host),
      server_(std::make_unique<httplib::Server>()),
      event_clients_(std::make_shared<std::atomic<int>>(0)),
      stopping_(std::make_shared<std::atomic<bool>>(false)) {
  if (options.port < 0 || options.port > 65535) throw std::runtime_error("port must be 0 to 65535");
  // Events clients hold a thread each; the rest of the pool serves everything else.
  server_->new_task_queue = [] { return new httplib::ThreadPool(ViewerServer::kMaxEventClients + 8); };
  server_->set_read_timeout(5, 0);
  server_->set_write_timeout(5, 0);
  server_->set_keep_alive_timeout(1);
  server_->set_payload_max_length(64 * 1024);
  // httplib's default sets SO_REUSEPORT, with which a second viewer would silently share the
  // port; SO_REUSEADDR alone lets a restarted viewer rebind while refusing a port in use.
  server_->set_socket_options([](int sock) {
    int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  routes();
  if (options.port == 0)
    port_ = server_->bind_to_any_port(host_);
  else
    port_ = server_->bind_to_port(host_, options.port) ? options.port : -1;
  if (port_ <= 0)
    throw std::runtime_error("cannot listen on " + host_ + ":" + std::to_string(options.port) +
                             " (in use, or not an address of this machine)");
  thread_ = std::thread([this] { server_->listen_after_bind(); });
  // httplib's stop() does nothing before the accept loop runs, so wait for it here.
  for (int i = 0; i < 5000 && !server_->is_running(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

ViewerServer::~ViewerServer() { stop(); }

std::string ViewerServer::url() const {
  const std::string h = host_.find(':') != std::string::npos && host_[0] != '[' ? "[" + host_ + "]" : host_;
  return "http://" + h + ":" + std::to_string(port_) + "/";
}

void ViewerServer::stop() {
  if (!thread_.joinable()) return;
  stopping_->store(true);
  server_->stop();
  thread_.join();
}

void ViewerServer::routes() {
  httplib::Server& s = *server_;
  const bool loopback = is_loopback_host(host_);
  s.set_pre_routing_handler([loopback](const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Cache-Control", "no-store");
    if (req.method != "GET" && req.method != "HEAD") {
      refuse(res, 405, "only GET is served");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (!safe_path(req.path)) {
      refuse(res, 400, "bad path");
      return httplib::Server::HandlerResponse::Handled;
    }
    if (loopback && req.has_header("Host") && !is_loopback_host(host_name(req.get_header_value("Host")))) {
      refuse(res, 403, "this viewer serves only its own host names");
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });
  s.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    try {
      std::rethrow_exception(ep);
    } catch (const SceneRefusal& e) {
      refuse(res, e.status, e.what());
    } catch (const std::exception& e) {
      refuse(res, 500, e.what());
    }
  });
  auto serve = [&s](const std::string& path, std::string_view bytes, const char* type) {
    s.Get(path, [bytes, type](const httplib::Request&, httplib::Response& res) {
      res.set_content(bytes.data(), bytes.size(), type);
    });
  };
  const std::string_view index = page_file("index.html");
  s.Get("/", [index](const httplib::Request&, httplib::Response& res) {
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' blob: data:; connect-src 'self'; frame-ancestors 'none'");
    res.set_content(index.data(), index.size(), "text/html; charset=utf-8");
  });
  serve("/viewer.js", page_file("viewer.js"), "text/javascript; charset=utf-8");
  serve("/viewer.css", page_file("viewer.css"), "text/css; charset=utf-8");
  serve("/three/three.min.js", three_.three_min_js, "text/javascript; charset=utf-8");
  serve("/three/OrbitControls.js", three_.orbit_controls_js, "text/javascript; charset=utf-8");

  auto scene = scene_;
  s.Get("/api/scene", [scene](const httplib::Request&, httplib::Response& res) {
    res.set_content(scene->describe().dump(), "application/json");
  });
  s.Get("/api/points", [scene](const httplib::Request& req, httplib::Response& res) {
    const std::string body = encode_points(scene->points(point_query(req)));
    res.set_content(body, "application/octet-stream");
  });
  s.Get(R"(/api/frame/(\d{1,9})/(rgb|depth)\.png)", [scene](const httplib::Request& req, httplib::Response& res) {
    const int64_t frame = std::stoll(req.matches[1].str());
    const FrameImage kind = req.matches[2].str() == "rgb" ? FrameImage::Rgb : FrameImage::DepthPreview;
    const auto png = scene->image(frame, kind);
    if (!png) return refuse(res, 404, "no such image for frame " + std::to_string(frame));
    res.set_content(*png, "image/png");
  });
  auto clients = event_clients_;
  auto stopping = stopping_;
  s.Get("/api/events", [scene, clients, stopping](const httplib::Request& req, httplib::Response& res) {
    if (!scene->live()) return refuse(res, 404, "a finished run sends no events");
    // ?max=N: end the stream after N frame events (scripted captures: a headless browser
    // waits for open connections to finish).
    size_t max_events = 0;
    if (req.has_param("max") && (!parse_number(req.get_param_value("max"), max_events) || max_events < 1))
      return refuse(res, 400, "max must be a number of events >= 1");
    if (clients->fetch_add(1) >= kMaxEventClients) {
      clients->fetch_sub(1);
      return refuse(res, 503, "too many viewers at once");
    }
    auto seen = std::make_shared<uint64_t>(~uint64_t(0));
    auto sent = std::make_shared<size_t>(0);
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider(
        "text/event-stream",
        [scene, seen, sent, max_events, stopping](size_t, httplib::DataSink& sink) {
          // One call per change (or a keep-alive comment each second, which also notices
          // a client that went away); the newest state only, so a slow client skips frames.
          // A change is always sent, even while stopping, so the end event gets out.
          const uint64_t v = scene->wait_for_change(*seen, std::chrono::milliseconds(1000));
          if (v == *seen && stopping->load()) {
            sink.done();
            return true;
          }
          std::string message = ": keep-alive\n\n";
          if (v != *seen) {
            *seen = v;
            message = "event: frame\ndata: " + scene->latest_event().dump() + "\n\n";
            ++*sent;
          }
          if (!sink.write(message.data(), message.size())) return false;
          if (scene->ended() || (max_events && *sent >= max_events)) {
            const std::string end = "event: end\ndata: {}\n\n";
            sink.write(end.data(), end.size());
            sink.done();
          }
          return true;
        },
        [clients](bool) { clients->fetch_sub(1); });
  });
}

}  // namespace longstream::cli::viewer
