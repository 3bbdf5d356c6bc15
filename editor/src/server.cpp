// editor::Server: routes, token and Host checks, limits (see server.hpp for the rules).
#include "speaku2/editor/server.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdio>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "assets.hpp"
#include "http_transport.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::editor {
namespace {

using nlohmann::json;

/// JSON answers: with the charset httplib (the transport) does not compress them (its brotli at the slowest
/// quality took 4.7 s for a 10-minute take's 870 kB state; loopback gains nothing from it).
constexpr const char* kJson = "application/json; charset=utf-8";

/// Connections served at once: a browser opens up to six per host, and a second tab as many.
constexpr std::size_t kServerThreads = 32;

/// Compares without stopping at the first difference: how long a refusal takes says nothing
/// about how much of a guessed token was right.
bool sameToken(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= unsigned(a[i] ^ b[i]);
  return diff == 0;
}

void sendError(http::Response& res, int status, const std::string& message) {
  res.status = status;
  res.setContent(json{{"error", message}}.dump(), kJson);
}

/// Headers on every answer: no caching (the token is in the URL), no referrer (the token must
/// not leave in a Referer), no sniffing, and a policy that lets the page load only its own
/// files and talk only to this server.
void secureHeaders(http::Response& res) {
  res.setHeader("Cache-Control", "no-store");
  res.setHeader("Referrer-Policy", "no-referrer");
  res.setHeader("X-Content-Type-Options", "nosniff");
  res.setHeader("X-Frame-Options", "DENY");
  res.setHeader("Content-Security-Policy",
                 "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; "
                 "connect-src 'self' blob: data:; media-src 'self' blob:; frame-ancestors 'none'");
}

std::optional<double> optionalNumber(const json& j, const char* key) {
  if (!j.contains(key) || j[key].is_null()) return std::nullopt;
  if (!j[key].is_number()) throw InputError(std::string("edit: save: '") + key + "' must be a number");
  return j[key].get<double>();
}

struct SaveBody {
  std::vector<EditedWord> words;
  std::vector<EditedPhone> phones;
};

SaveBody parseSaveBody(const std::string& body) {
  const json doc = json::parse(body, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("words") || !doc["words"].is_array()) {
    throw InputError("edit: save: the request is not a JSON object with a \"words\" array");
  }
  std::vector<EditedWord> words;
  for (const auto& jw : doc["words"]) {
    if (!jw.is_object()) throw InputError("edit: save: every word must be an object");
    EditedWord w;
    const auto start = optionalNumber(jw, "start"), end = optionalNumber(jw, "end");
    if (!start || !end) throw InputError("edit: save: every word needs \"start\" and \"end\" in seconds");
    w.startSec = *start;
    w.endSec = *end;
    w.dominance = optionalNumber(jw, "dominance");
    if (jw.contains("emotion") && jw["emotion"].is_string()) w.emotion = jw["emotion"].get<std::string>();
    words.push_back(w);
  }
  std::vector<EditedPhone> phones;
  if (doc.contains("phones") && doc["phones"].is_array()) {
    for (const auto& jp : doc["phones"]) {
      if (!jp.is_object()) throw InputError("edit: save: every phone must be an object");
      const auto start = optionalNumber(jp, "start"), end = optionalNumber(jp, "end");
      if (!start || !end) throw InputError("edit: save: every phone needs \"start\" and \"end\" in seconds");
      phones.push_back({*start, *end});
    }
  }
  return {std::move(words), std::move(phones)};
}

void handle(std::vector<std::unique_ptr<Take>>& takes, const std::string& method, const std::string& rest,
            const http::Request& req, http::Response& res) {
  const std::string path = rest.empty() ? "index.html" : rest;
  if (path.rfind("api/", 0) != 0) {
    const Asset* asset = method == "GET" ? findAsset(path) : nullptr;
    if (!asset) return sendError(res, 404, "edit: no such page: /" + path);
    res.setContent(std::string(asset->bytes), std::string(contentType(path)));
    return;
  }
  if (path == "api/queue" && method == "GET") {
    json queue = json::array();
    for (std::size_t i = 0; i < takes.size(); ++i) {
      const auto e = queueEntry(takes[i]->source());
      queue.push_back({{"id", i}, {"name", e.name}, {"words", e.words}, {"mismatches", e.mismatches},
                       {"lowConfidence", e.lowConfidence}, {"open", takes[i]->isOpen()}});
    }
    res.setContent(queue.dump(), kJson);
    return;
  }
  // api/take/N[/what]
  static const std::string kTake = "api/take/";
  if (path.rfind(kTake, 0) != 0) return sendError(res, 404, "edit: no such API: /" + path);
  std::string tail = path.substr(kTake.size());
  const std::size_t slash = tail.find('/');
  const std::string number = tail.substr(0, slash);
  const std::string what = slash == std::string::npos ? "" : tail.substr(slash + 1);
  if (number.empty() || number.size() > 6 || !std::all_of(number.begin(), number.end(), ::isdigit) ||
      std::stoul(number) >= takes.size()) {
    return sendError(res, 404, "edit: no take " + number + " in this queue");
  }
  Take& take = *takes[std::stoul(number)];
  if (method == "GET") {
    if (what.empty()) return res.setContent(take.stateJson(), kJson);
    if (what == "audio.wav") return res.setContent(take.playbackWav(), "audio/wav");
    if (what == "peaks") return res.setContent(take.peaks(), "application/octet-stream");
    if (what == "spectrogram") return res.setContent(take.spectrogram(), "application/octet-stream");
    if (what == "head.glb") return res.setContent(take.headGlb(), "model/gltf-binary");
    if (what == "keys") {
      const auto param = req.params.find("strategy");
      const std::string strategy = param != req.params.end() ? param->second : "natural";
      return res.setContent(take.keysJson(strategy), kJson);
    }
  } else if (method == "POST" && what == "save") {
    const auto body = parseSaveBody(req.body);
    const auto result = take.save(body.words, body.phones);
    json written = json::array();
    for (const auto& p : result.written) written.push_back(p.string());
    res.setContent(json{{"written", written}, {"seconds", result.seconds}, {"diagnostics", result.diagnostics},
                         {"state", json::parse(take.stateJson())}}
                        .dump(),
                    kJson);
    return;
  } else if (what == "recovery" && method == "PUT") {
    if (json::parse(req.body, nullptr, false).is_discarded()) {
      return sendError(res, 400, "edit: recovery: the request body is not JSON");
    }
    take.writeRecovery(req.body);
    return res.setContent("{}", kJson);
  } else if (what == "recovery" && method == "DELETE") {
    take.removeRecovery();
    return res.setContent("{}", kJson);
  }
  sendError(res, 404, "edit: no such API: " + method + " /" + path);
}

}  // namespace

std::string randomToken() {
  std::random_device device;
  std::string out;
  for (int i = 0; i < 4; ++i) {
    char buf[9];
    std::snprintf(buf, sizeof buf, "%08x", unsigned(device()));
    out += buf;
  }
  return out;
}

namespace {

/// The transport module's entry point, loaded once per process: libspeaku2_http.so next to
/// the executable (the build tree), in ../lib/speaku2 beside its bin/ (an installed copy), or
/// where this build wrote it (the tests' executables live elsewhere).
http::CreateFn transportEntry() {
  static std::once_flag once;
  static http::CreateFn entry = nullptr;
  static std::string failure;
  std::call_once(once, [] {
    namespace fs = std::filesystem;
    std::vector<fs::path> candidates;
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
      candidates.push_back(exe.parent_path() / http::kModuleFile);
      candidates.push_back(exe.parent_path().parent_path() / "lib" / "speaku2" / http::kModuleFile);
    }
#ifdef SPEAKU2_HTTP_MODULE_BUILD_PATH
    candidates.emplace_back(SPEAKU2_HTTP_MODULE_BUILD_PATH);
#endif
    std::string looked;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const fs::path& path = candidates[k];
      if (std::find(candidates.begin(), candidates.begin() + std::ptrdiff_t(k), path) != candidates.begin() + std::ptrdiff_t(k)) {
        continue;  // the build tree's path is also the executable's folder
      }
      looked += (looked.empty() ? "" : ", ") + path.string();
      if (!fs::exists(path, ec)) continue;
      void* module = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!module) {
        failure = "edit: cannot load the editor's web server " + path.string() + ": " + ::dlerror() +
                  "; install libcpp-httplib (bash scripts/setup.sh demo) or build speaku2 again";
        return;
      }
      entry = reinterpret_cast<http::CreateFn>(::dlsym(module, http::kCreateSymbol));
      if (!entry) failure = "edit: " + path.string() + " is not speaku2's web server module; build speaku2 again";
      return;  // the module stays loaded for the process
    }
    failure = std::string("edit: the editor's web server (") + http::kModuleFile + ") is missing; looked in " +
              looked + "; build speaku2 again (cmake --build) or install it (cmake --install)";
  });
  if (!entry) throw Error(failure);
  return entry;
}

}  // namespace

void requireServerModule() { (void)transportEntry(); }

struct Server::Impl {
  std::unique_ptr<http::Transport> http;
};

Server::Server(std::vector<std::unique_ptr<Take>>& takes, int port, std::string token)
    : takes_(takes), port_(port), token_(token.empty() ? randomToken() : std::move(token)),
      impl_(std::make_unique<Impl>()) {
  http::Options options;
  options.maxBodyBytes = kMaxBodyBytes;
  // httplib keeps a thread per open connection, idle keep-alive ones included, in a pool of 8:
  // a browser's six connections plus its speculative ones took them all, and the page's next
  // request waited out the 5 s keep-alive timeout (the 10-minute take's waveform came after 8 s).
  options.threads = kServerThreads;
  options.keepAliveSec = 1;
  options.preRoute = [this](const http::Request& req, http::Response& res) {
    secureHeaders(res);
    // Host: what the browser thinks it is talking to. A page of another site that made its
    // name resolve to 127.0.0.1 (DNS rebinding) sends its own name here.
    const std::string hostName = req.host.substr(0, req.host.rfind(':'));
    if (hostName != "127.0.0.1" && hostName != "localhost") {
      sendError(res, 403, "edit: refused: this server answers only http://127.0.0.1 and http://localhost");
      return true;
    }
    const std::string prefix = "/" + token_;
    const bool tokenOk = req.path.size() >= prefix.size() && sameToken(req.path.substr(0, prefix.size()), prefix) &&
                         (req.path.size() == prefix.size() || req.path[prefix.size()] == '/');
    if (!tokenOk) {
      sendError(res, 403,
                "edit: refused: the address lacks this session's token; open the URL speaku2 edit printed");
      return true;
    }
    if (req.path.size() == prefix.size()) {  // "/TOKEN" -> "/TOKEN/", so relative URLs work
      res.status = 302;
      res.setHeader("Location", prefix + "/");
      return true;
    }
    return false;
  };
  options.route = [this](const http::Request& req, http::Response& res) {
    const std::string rest = req.path.substr(token_.size() + 2);  // after "/TOKEN/"
    try {
      handle(takes_, req.method, rest, req, res);
    } catch (const speaku2::Error& e) {
      sendError(res, 400, e.what());
    } catch (const std::exception& e) {
      sendError(res, 500, std::string("edit: internal error: ") + e.what());
    }
  };
  impl_->http.reset(transportEntry()(&options));
  if (!impl_->http) throw Error("edit: the editor's web server could not start (out of memory?)");
}

Server::~Server() { stop(); }

void Server::bind() {
  const int port = impl_->http->bind("127.0.0.1", port_);
  if (port > 0) {
    port_ = port;
    return;
  }
  throw InputError("edit: cannot listen on 127.0.0.1:" + std::to_string(port_) +
                   ": the port is in use (another speaku2 edit?) or not allowed; pick another with "
                   "--port N, or --port 0 for any free one");
}

std::string Server::url() const { return "http://127.0.0.1:" + std::to_string(port_) + "/" + token_ + "/"; }

void Server::run() { impl_->http->run(); }

void Server::stop() {
  if (impl_ && impl_->http) impl_->http->stop();
}

void Server::waitUntilReady() const {
  while (!impl_->http->isRunning()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
}

}  // namespace speaku2::editor
