#include "speaku2/core/interrupts.hpp"

#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <thread>

namespace speaku2::core {
namespace {

struct State {
  std::mutex mutex;
  std::condition_variable idle;
  int writing = 0;          ///< WriteInProgress objects alive
  bool ending = false;      ///< an interrupt arrived: the process is ending
  std::multiset<std::filesystem::path> scratch;
};

State& state() {
  // Leaked on purpose: the signal thread may still use it while static objects are destroyed
  // at exit.
  static State* s = new State;
  return *s;
}

sigset_t interruptSignals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGHUP);
  return set;
}

/// Removes `dir` while the process's other threads may still be writing in it (the decoder
/// opens a new senone log per decode): a file made after its folder was listed makes one
/// remove_all fail with "directory not empty", so it is repeated, for at most about a second.
void removeWhileOthersWrite(const std::filesystem::path& dir) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    std::error_code eec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(dir, eec))) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

/// Waits for good once the process is ending; `lock` holds the state's mutex.
void blockIfEnding(std::unique_lock<std::mutex>& lock, State& s) {
  s.idle.wait(lock, [&] { return !s.ending; });
}

[[noreturn]] void endBy(int sig) {
  State& s = state();
  {
    std::unique_lock lock(s.mutex);
    s.ending = true;
    s.idle.wait(lock, [&] { return s.writing == 0; });
    for (const auto& dir : s.scratch) removeWhileOthersWrite(dir);
  }
  // The default action, from this thread with the signal unblocked: the process ends as it
  // would have without us.
  signal(sig, SIG_DFL);
  const sigset_t set = interruptSignals();
  pthread_sigmask(SIG_UNBLOCK, &set, nullptr);
  raise(sig);
  std::_Exit(128 + sig);  // not reached
}

}  // namespace

void installInterruptHandling() {
  static std::once_flag once;
  std::call_once(once, [] {
    const sigset_t set = interruptSignals();
    if (pthread_sigmask(SIG_BLOCK, &set, nullptr) != 0) return;
    state();  // constructed before the thread can need it
    std::thread([set] {
      int sig = 0;
      while (sigwait(&set, &sig) != 0) {
      }
      endBy(sig);
    }).detach();
  });
}

WriteInProgress::WriteInProgress() {
  State& s = state();
  std::unique_lock lock(s.mutex);
  s.idle.wait(lock, [&] { return !s.ending; });  // ending: wait for the end, write nothing
  ++s.writing;
}

WriteInProgress::~WriteInProgress() {
  State& s = state();
  {
    const std::lock_guard lock(s.mutex);
    --s.writing;
  }
  s.idle.notify_all();
}

void waitIfInterrupted() {
  State& s = state();
  std::unique_lock lock(s.mutex);
  blockIfEnding(lock, s);
}

ScratchFolder::ScratchFolder(std::filesystem::path dir) : dir_(std::move(dir)), registered_(true) {
  State& s = state();
  std::unique_lock lock(s.mutex);
  blockIfEnding(lock, s);
  s.scratch.insert(dir_);
}

ScratchFolder::ScratchFolder(std::filesystem::path dir, std::error_code& ec) : dir_(std::move(dir)) {
  State& s = state();
  std::unique_lock lock(s.mutex);
  blockIfEnding(lock, s);
  std::filesystem::create_directory(dir_, ec);  // false without an error: it is there already
  if (ec) return;
  s.scratch.insert(dir_);
  registered_ = true;
}

ScratchFolder::~ScratchFolder() {
  State& s = state();
  if (!registered_) return;
  const std::lock_guard lock(s.mutex);
  if (const auto it = s.scratch.find(dir_); it != s.scratch.end()) s.scratch.erase(it);
}

}  // namespace speaku2::core
