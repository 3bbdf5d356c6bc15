#include "speaku2/core/scratch.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <memory>
#include <mutex>
#include <random>
#include <set>

#include "speaku2/core/error.hpp"
#include "speaku2/core/interrupts.hpp"

namespace speaku2::core {
namespace {

namespace fs = std::filesystem;

constexpr auto kOtherHostAge = std::chrono::hours(24);  ///< a shared folder's other machines
constexpr auto kOldNameAge = std::chrono::hours(1);     ///< `.NAME.tmpDIGITS` of earlier versions

/// This machine's name with the characters a name field cannot hold ('-', '/') replaced.
const std::string& hostTag() {
  static const std::string tag = [] {
    char buf[256] = {};
    if (gethostname(buf, sizeof buf - 1) != 0 || buf[0] == '\0') return std::string("host");
    std::string s(buf);
    for (auto& c : s) {
      if (c == '-' || c == '/' || c == '.') c = '_';
    }
    return s;
  }();
  return tag;
}

bool allDigits(const std::string& s) {
  if (s.empty()) return false;
  for (const char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

/// "HOST-PID" (or "HOST-PID-RANDOM") after a prefix: the host and the pid, if it parses.
bool parseOwner(const std::string& rest, std::string& host, long& pid) {
  const auto dash = rest.find('-');
  if (dash == std::string::npos || dash == 0) return false;
  host = rest.substr(0, dash);
  std::string p = rest.substr(dash + 1);
  if (const auto d2 = p.find('-'); d2 != std::string::npos) {
    if (!allDigits(p.substr(d2 + 1))) return false;
    p = p.substr(0, d2);
  }
  if (!allDigits(p) || p.size() > 9) return false;
  pid = std::stol(p);
  return true;
}

bool olderThan(const fs::path& p, std::chrono::hours age) {
  std::error_code ec;
  const auto t = fs::last_write_time(p, ec);
  if (ec) return false;
  return fs::file_time_type::clock::now() - t > age;
}

/// A leftover of a process that is gone: this host and no such process, or another host and old.
bool ownerGone(const fs::path& p, const std::string& host, long pid) {
  if (host != hostTag()) return olderThan(p, kOtherHostAge);
  if (pid == static_cast<long>(getpid())) return false;
  return kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH;
}

std::string randomTag() {
  static std::mutex m;
  static std::mt19937_64 rng{std::random_device{}()};
  const std::lock_guard<std::mutex> lock(m);
  return std::to_string(rng() % 1000000000000ULL);
}

}  // namespace

int removeStaleTemporaries(const fs::path& dir) {
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() < 2 || name[0] != '.') continue;
    bool stale = false;
    static const std::string kPrefix = ".speaku2-";
    if (name.compare(0, kPrefix.size(), kPrefix) == 0) {
      const auto dot = name.rfind('.');
      const std::string suffix = name.substr(dot + 1);
      std::string host;
      long pid = 0;
      if (dot > kPrefix.size() && (suffix == "tmp" || suffix == "probe") &&
          parseOwner(name.substr(kPrefix.size(), dot - kPrefix.size()), host, pid)) {
        stale = ownerGone(it->path(), host, pid);
      }
    } else if (const auto at = name.rfind(".tmp"); at != std::string::npos && at > 1 &&
                                                   allDigits(name.substr(at + 4))) {
      stale = olderThan(it->path(), kOldNameAge);  // `.NAME.tmpDIGITS`, before this scheme
    }
    std::error_code rec;
    if (stale && it->is_regular_file(rec) && fs::remove(it->path(), rec)) ++removed;
  }
  return removed;
}

fs::path temporaryName(const fs::path& dir, const std::string& suffix) {
  static std::mutex m;
  static std::set<std::string> cleaned;
  {
    std::error_code ec;
    const auto key = fs::weakly_canonical(dir.empty() ? fs::path(".") : dir, ec).string();
    const std::lock_guard<std::mutex> lock(m);
    if (cleaned.insert(key).second) removeStaleTemporaries(dir.empty() ? fs::path(".") : dir);
  }
  return dir / (".speaku2-" + hostTag() + "-" + std::to_string(getpid()) + "-" + randomTag() + "." + suffix);
}

namespace {

struct ProcessScratch {
  fs::path dir;
  std::unique_ptr<ScratchFolder> onInterrupt;
  ~ProcessScratch() {
    std::error_code ec;
    if (!dir.empty()) fs::remove_all(dir, ec);
  }
};

}  // namespace

const fs::path& processScratchFolder() {
  static std::mutex m;
  static ProcessScratch scratch;
  const std::lock_guard<std::mutex> lock(m);
  if (!scratch.dir.empty()) return scratch.dir;
  std::error_code ec;
  fs::path base = fs::temp_directory_path(ec);
  if (ec) base = "/tmp";
  static const std::string kPrefix = "speaku2-";
  for (fs::directory_iterator it(base, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    std::string host;
    long pid = 0;
    std::error_code dec;
    if (name.compare(0, kPrefix.size(), kPrefix) == 0 && it->is_directory(dec) &&
        parseOwner(name.substr(kPrefix.size()), host, pid) && name.find('-', kPrefix.size() + host.size() + 1) == std::string::npos &&
        ownerGone(it->path(), host, pid)) {
      fs::remove_all(it->path(), dec);
    }
  }
  const fs::path dir = base / (kPrefix + hostTag() + "-" + std::to_string(getpid()));
  auto onInterrupt = std::make_unique<ScratchFolder>(dir, ec);  // made and registered at once
  if (ec) {
    throw Error("cannot create a scratch folder " + dir.string() + ": " + ec.message() +
                "; set TMPDIR to a writable folder");
  }
  fs::permissions(dir, fs::perms::owner_all, fs::perm_options::replace, ec);
  scratch.onInterrupt = std::move(onInterrupt);
  scratch.dir = dir;
  return scratch.dir;
}

}  // namespace speaku2::core
