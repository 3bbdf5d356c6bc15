// libspeaku2_http.so: the editor's HTTP transport (editor/src/http_transport.hpp) over
// cpp-httplib. Loaded by `speaku2 edit` only (dlopen), so that no other command maps the
// libraries Debian's libcpp-httplib brings (OpenSSL, zlib, brotli).
#include <httplib.h>
#include <sys/socket.h>

#include <memory>
#include <utility>

#include "http_transport.hpp"

namespace speaku2::editor::http {
namespace {

/// The request as the editor reads it; the pre-route reads only the Host header and the path,
/// so the body (up to kMaxBodyBytes) and the parameters are copied for the route alone.
Request toRequest(const httplib::Request& req, bool whole) {
  Request r;
  r.method = req.method;
  r.path = req.path;
  r.host = req.get_header_value("Host");
  if (whole) {
    r.body = req.body;
    for (const auto& [name, value] : req.params) r.params.emplace(name, value);  // keeps the first
  }
  return r;
}

/// The answer into httplib's, its body moved, not copied (a take's playback WAV is tens of MB):
/// what Response::set_content does, without its copy.
void fromResponse(Response&& r, httplib::Response& res) {
  res.status = r.status;
  for (const auto& [name, value] : r.headers) res.set_header(name, value);
  if (!r.contentType.empty() || !r.body.empty()) {
    res.body = std::move(r.body);
    const auto types = res.headers.equal_range("Content-Type");
    res.headers.erase(types.first, types.second);
    res.set_header("Content-Type", r.contentType);
  }
}

class HttplibTransport final : public Transport {
 public:
  explicit HttplibTransport(const Options& options) : options_(options) {
    http_.set_payload_max_length(options_.maxBodyBytes);
    const std::size_t threads = options_.threads;
    http_.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    http_.set_keep_alive_timeout(options_.keepAliveSec);
    // httplib's default sets SO_REUSEPORT, with which a second server binds the same port and
    // takes half the connections; SO_REUSEADDR alone still lets a restarted server take its
    // port back while old connections linger in TIME_WAIT.
    http_.set_socket_options([](socket_t sock) {
      int yes = 1;
      ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    });
    http_.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
      Response r;
      const bool handled = options_.preRoute && options_.preRoute(toRequest(req, false), r);
      // The headers the pre-route set hold for every answer, the routes' included.
      fromResponse(std::move(r), res);
      if (handled) return httplib::Server::HandlerResponse::Handled;
      res.status = -1;  // let httplib pick the route's status
      return httplib::Server::HandlerResponse::Unhandled;
    });
    const auto route = [this](const httplib::Request& req, httplib::Response& res) {
      Response r;
      if (options_.route) options_.route(toRequest(req, true), r);
      fromResponse(std::move(r), res);
    };
    http_.Get(".*", route);
    http_.Post(".*", route);
    http_.Put(".*", route);
    http_.Delete(".*", route);
  }

  int bind(const std::string& host, int port) override {
    if (port == 0) return http_.bind_to_any_port(host);
    return http_.bind_to_port(host, port) ? port : -1;
  }
  void run() override { http_.listen_after_bind(); }
  void stop() override { http_.stop(); }
  bool isRunning() const override { return http_.is_running(); }

 private:
  Options options_;
  httplib::Server http_;
};

}  // namespace
}  // namespace speaku2::editor::http

extern "C" __attribute__((visibility("default"))) speaku2::editor::http::Transport* speaku2_http_transport_create(
    const speaku2::editor::http::Options* options) {
  try {
    return new speaku2::editor::http::HttplibTransport(*options);
  } catch (...) {
    return nullptr;
  }
}
