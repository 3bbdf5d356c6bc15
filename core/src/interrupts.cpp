#include "speaku2/core/interrupts.hpp"

#include <pthread.h>
#include <signal.h>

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

[[noreturn]] void endBy(int sig) {
  State& s = state();
  {
    std::unique_lock lock(s.mutex);
    s.ending = true;
    s.idle.wait(lock, [&] { return s.writing == 0; });
    for (const auto& dir : s.scratch) {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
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

ScratchFolder::ScratchFolder(std::filesystem::path dir) : dir_(std::move(dir)) {
  State& s = state();
  const std::lock_guard lock(s.mutex);
  s.scratch.insert(dir_);
}

ScratchFolder::~ScratchFolder() {
  State& s = state();
  const std::lock_guard lock(s.mutex);
  if (const auto it = s.scratch.find(dir_); it != s.scratch.end()) s.scratch.erase(it);
}

}  // namespace speaku2::core
