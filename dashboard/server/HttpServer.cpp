#include "dashboard/server/HttpServer.h"

#include <httplib.h>

#include <atomic>

#include "dashboard/server/WebAssets.h"

namespace gei::dashboard {

namespace {
// Viewers at once on /events: each holds an HTTP thread for as long as it is connected,
// and the pool must keep threads free for the page's files.
constexpr int kMaxStreams = 8;
constexpr int kHttpThreads = kMaxStreams + 4;
// A stream says something at least this often, so that a closed viewer is noticed.
constexpr std::chrono::seconds kKeepAlive{2};

std::string sseEvent(const nlohmann::json& state) { return "event: state\ndata: " + state.dump() + "\n\n"; }
}  // namespace

struct HttpServer::Impl {
  explicit Impl(DashboardModel& m) : model(m) {}
  DashboardModel& model;
  httplib::Server server;
  std::atomic<int> streams{0};
};

HttpServer::HttpServer(DashboardModel& model) : impl_(std::make_unique<Impl>(model)) {
  auto& svr = impl_->server;
  auto* impl = impl_.get();
  svr.new_task_queue = [] { return new httplib::ThreadPool(kHttpThreads); };
  svr.set_write_timeout(2, 0);
  svr.set_read_timeout(5, 0);
  svr.set_keep_alive_max_count(20);
  const auto asset = [](const std::string& path, httplib::Response& res) {
    const WebAsset* a = findWebAsset(path);
    if (a == nullptr) {
      res.status = 404;
      res.set_content("no such page: " + path + "\n", "text/plain");
      return;
    }
    res.set_content(std::string(a->body), std::string(a->content_type).c_str());
    res.set_header("Cache-Control", "no-cache");
  };
  svr.Get("/", [asset](const httplib::Request&, httplib::Response& res) { asset("/index.html", res); });
  svr.Get(R"(/([A-Za-z0-9_.-]+\.(html|js|css|svg)))",
          [asset](const httplib::Request& req, httplib::Response& res) { asset(req.path, res); });
  svr.Get("/layout.json", [impl](const httplib::Request&, httplib::Response& res) {
    res.set_content(impl->model.layout().dump(), "application/json");
  });
  svr.Get("/state.json", [impl](const httplib::Request&, httplib::Response& res) {
    res.set_content(impl->model.state().dump(), "application/json");
    res.set_header("Cache-Control", "no-store");
  });
  svr.Get("/events", [impl](const httplib::Request&, httplib::Response& res) {
    if (impl->streams.fetch_add(1) >= kMaxStreams) {
      impl->streams.fetch_sub(1);
      res.status = 503;
      res.set_content("too many viewers on this dashboard (at most " + std::to_string(kMaxStreams) + ")\n",
                      "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Accel-Buffering", "no");
    auto sent = std::make_shared<std::uint64_t>(0);
    auto first = std::make_shared<bool>(true);
    res.set_chunked_content_provider(
        "text/event-stream",
        [impl, sent, first](size_t, httplib::DataSink& sink) {
          // A viewer gets the whole state at once when it connects, then the newest after
          // each change (states in between are skipped when it is slower than the run).
          std::string chunk;
          bool send_state = true;
          if (*first) {
            *first = false;
            chunk = "retry: 1000\n\n";  // the browser reconnects after 1 s if cut
          } else if (impl->model.waitNewer(*sent, kKeepAlive) <= *sent) {
            chunk = ": keep-alive\n\n";
            send_state = false;
          }
          if (impl->model.closed()) {
            sink.done();
            return true;
          }
          if (send_state) {
            const auto state = impl->model.state();
            *sent = state["version"].get<std::uint64_t>();
            chunk += sseEvent(state);
          }
          return sink.write(chunk.data(), chunk.size());
        },
        [impl](bool) { impl->streams.fetch_sub(1); });
  });
}

HttpServer::~HttpServer() { stop(); }

BindResult HttpServer::bind(int port) {
  BindResult r;
  auto& svr = impl_->server;
  if (port == 0) {
    r.port = svr.bind_to_any_port("127.0.0.1");
    r.ok = r.port > 0;
  } else {
    r.ok = svr.bind_to_port("127.0.0.1", port);
    r.port = port;
  }
  if (!r.ok)
    r.error = port == 0 ? "cannot bind any port on 127.0.0.1"
                        : "cannot listen on 127.0.0.1:" + std::to_string(port) +
                              " (the port is in use or not allowed); expected a free port, e.g. --port 0 for any";
  return r;
}

void HttpServer::serve() { impl_->server.listen_after_bind(); }

void HttpServer::stop() {
  impl_->model.close();
  impl_->server.stop();
}

int HttpServer::streams() const { return impl_->streams.load(); }

}  // namespace gei::dashboard
