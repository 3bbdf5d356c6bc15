#pragma once
// The browser editor's local HTTP server (cpp-httplib, in the module libspeaku2_http.so that
// only `speaku2 edit` loads: src/http_transport.hpp): the page embedded in the binary and a
// small JSON/binary API over the takes of one `speaku2 edit`. Safety (docs/editor.md):
//  * it listens on 127.0.0.1 only;
//  * every request must carry the random token in its path (/TOKEN/...), else 403, so other
//    pages in the browser and other local users cannot read or drive it; a Host header that
//    is not 127.0.0.1 or localhost is refused too (DNS rebinding);
//  * no path of the request names a file: the page's files come from the binary, and a take
//    is addressed by its number in the queue, so nothing outside the takes' folders is read or
//    written;
//  * request bodies are limited (kMaxBodyBytes, 413 above it).

#include <atomic>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "speaku2/editor/take.hpp"

namespace speaku2::editor {

/// The port `speaku2 edit` listens on without --port.
inline constexpr int kDefaultPort = 8231;
/// Largest request body, bytes: a Save of a 10-minute take (about 1500 words) is ~150 kB.
inline constexpr std::size_t kMaxBodyBytes = 4u << 20;

/// A take of the review queue as listed before it is opened.
struct QueueEntry {
  std::string name;
  int words = 0;
  int mismatches = 0;     ///< review rows "mismatch" (flagged, retyped, added, dropped)
  int lowConfidence = 0;  ///< review rows "low-confidence"
};

/// The queue entry of a take from its NAME.review.tsv (counts 0 without one).
QueueEntry queueEntry(const TakeSource& source);

/// The takes of a finished `sync` or `batch` folder: every NAME with a
/// .speaku2/NAME.history.tsv below `outDir`, its audio and script from the editor's record
/// (writeTakeRecord), else from the batch summary (batch-summary.tsv or .json: the audio path;
/// the script: AUDIO's same-named .txt, else the words the take was aligned with). Ordered for
/// review: most suspected mismatches first, then most low-confidence words, then by name.
/// Throws InputError when `outDir` holds no take, or a take's audio cannot be found, naming it
/// and what to do.
std::vector<TakeSource> findTakes(const std::filesystem::path& outDir);

class Server {
 public:
  /// `takes` are served in this order as the queue; they must outlive the server.
  Server(std::vector<std::unique_ptr<Take>>& takes, int port = kDefaultPort, std::string token = "");
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// Binds 127.0.0.1:port (port 0: any free port). Throws InputError naming the port and
  /// what to do when it is in use.
  void bind();
  int port() const { return port_; }
  const std::string& token() const { return token_; }
  /// http://127.0.0.1:PORT/TOKEN/
  std::string url() const;
  /// Serves until stop(); call after bind().
  void run();
  void stop();
  /// Waits until run() accepts connections (for tests that run it on a thread).
  void waitUntilReady() const;

 private:
  struct Impl;
  std::vector<std::unique_ptr<Take>>& takes_;
  int port_;
  std::string token_;
  std::unique_ptr<Impl> impl_;
};

/// Loads the module that speaks HTTP (libspeaku2_http.so) if it is not loaded yet. Throws
/// Error naming where it looked and what to do when it is missing or cannot be loaded; Server's
/// constructor does the same.
void requireServerModule();

/// 32 hex digits from std::random_device (128 bits).
std::string randomToken();

}  // namespace speaku2::editor
