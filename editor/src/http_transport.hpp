#pragma once
// The editor server's HTTP transport, behind an interface of plain C++ types so that the
// library speaking HTTP (cpp-httplib, which Debian builds with OpenSSL, zlib and brotli) lives
// in a module of its own, libspeaku2_http.so (editor/http/), loaded only by `speaku2 edit`:
// every other command starts without those libraries (4.7 ms and ~250 page faults less per
// process, docs/accuracy.md "Speed"). Private to the editor.

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace speaku2::editor::http {

struct Request {
  std::string method;  ///< GET, POST, PUT, DELETE, ...
  std::string path;    ///< without the query
  std::string host;    ///< the Host header
  std::string body;
  std::map<std::string, std::string> params;  ///< query parameters (the first of each name)
};

struct Response {
  int status = 200;
  std::string body;
  std::string contentType;
  std::vector<std::pair<std::string, std::string>> headers;
  void setHeader(std::string name, std::string value) { headers.emplace_back(std::move(name), std::move(value)); }
  void setContent(std::string content, std::string type) {
    body = std::move(content);
    contentType = std::move(type);
  }
};

struct Options {
  std::size_t maxBodyBytes = 0;  ///< larger bodies get 413 before any handler runs
  std::size_t threads = 1;       ///< connections served at once
  int keepAliveSec = 1;
  /// Every request first, with its method, path and Host only (no body, no parameters): true
  /// when it has answered (the request goes no further).
  std::function<bool(const Request&, Response&)> preRoute;
  /// Then GET, POST, PUT and DELETE requests of any path.
  std::function<void(const Request&, Response&)> route;
};

class Transport {
 public:
  virtual ~Transport() = default;
  /// Binds host:port (port 0: any free one, SO_REUSEADDR without SO_REUSEPORT); the port, or
  /// -1 when it cannot.
  virtual int bind(const std::string& host, int port) = 0;
  /// Serves until stop(); after bind().
  virtual void run() = 0;
  virtual void stop() = 0;
  virtual bool isRunning() const = 0;
};

/// The module's one entry point (extern "C", found with dlsym): a new transport, or nullptr.
using CreateFn = Transport* (*)(const Options*);
inline constexpr const char* kCreateSymbol = "speaku2_http_transport_create";
inline constexpr const char* kModuleFile = "libspeaku2_http.so";

}  // namespace speaku2::editor::http
