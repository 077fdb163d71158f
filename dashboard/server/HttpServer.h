#pragma once
// The dashboard's web server on 127.0.0.1: the page (GET /, /app.js, /style.css), the
// feeder (GET /layout.json), the state (GET /state.json) and a server-sent event stream
// (GET /events) that sends the whole state at once, then again after each change. Each
// viewer's stream runs on its own HTTP thread and sends only the latest state, so a slow
// viewer skips states and a stuck one is dropped after the write timeout; the feed that
// fills the model never waits on a viewer.
#include <memory>
#include <string>

#include "dashboard/core/DashboardModel.h"

namespace httplib {
class Server;
}

namespace gei::dashboard {

struct BindResult {
  bool ok = false;
  int port = 0;        // the port bound (the one chosen when asked for 0)
  std::string error;   // why not, when !ok
};

class HttpServer {
 public:
  explicit HttpServer(DashboardModel& model);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds 127.0.0.1:port (0: any free port).
  BindResult bind(int port);
  // Serves until stop(), on the calling thread.
  void serve();
  // From any thread: ends serve() and every stream.
  void stop();
  int streams() const;  // viewers connected to /events now

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gei::dashboard
