// Ctrl-C (SIGINT) and kill (SIGTERM) in the middle of a run (core/interrupts.hpp): whenever
// the signal lands, the process ends by it, OUTDIR holds either the whole set of outputs or
// none of them and no temporary file, and no scratch folder is left in TMPDIR (the decoder's
// senone logs used to stay there, /tmp/speaku2-senones-*, and a signal between two renames
// left half of a set new).
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "run_cli.hpp"

extern char** environ;

namespace speaku2 {
namespace {

using test::ScratchDir;

/// Starts `speaku2 args...` with TMPDIR set to `tmpdir`; returns its pid.
pid_t spawnWithTmpdir(const std::vector<std::string>& args, const std::string& tmpdir) {
  std::vector<std::string> argvStore{SPEAKU2_BINARY};
  argvStore.insert(argvStore.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argvStore) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envStore{"TMPDIR=" + tmpdir};
  for (char** e = environ; *e != nullptr; ++e) {
    if (std::string(*e).rfind("TMPDIR=", 0) != 0) envStore.emplace_back(*e);
  }
  std::vector<char*> envp;
  for (auto& e : envStore) envp.push_back(e.data());
  envp.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, SPEAKU2_BINARY, &actions, nullptr, argv.data(), envp.data());
  posix_spawn_file_actions_destroy(&actions);
  return rc == 0 ? pid : -1;
}

TEST(Interrupt, EndsByTheSignalWithAWholeSetOrNoneAndNoScratchFolder) {
  const std::vector<std::string> set = {".speaku2", "mfa_cold_corpus.chart.txt", "mfa_cold_corpus.keys.json",
                                        "mfa_cold_corpus.mel", "mfa_cold_corpus.phones.tsv",
                                        "mfa_cold_corpus.words.tsv"};
  int interrupted = 0;
  for (const int sig : {SIGINT, SIGTERM}) {
    for (const int delayMs : {30, 150, 400, 800, 1500}) {
      ScratchDir out("interrupt-out");
      ScratchDir tmp("interrupt-tmp");
      const pid_t pid = spawnWithTmpdir({"sync", test::testAudio("mfa_cold_corpus.flac"), "--script",
                                         test::testAudio("mfa_cold_corpus.txt"), "-o", out.path().string(), "-q"},
                                        tmp.path().string());
      ASSERT_GT(pid, 0);
      std::this_thread::sleep_for(std::chrono::milliseconds(delayMs));
      kill(pid, sig);
      int status = 0;
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
      const std::string when = "signal " + std::to_string(sig) + " after " + std::to_string(delayMs) + " ms";
      if (WIFSIGNALED(status)) {
        EXPECT_EQ(WTERMSIG(status), sig) << when;
        ++interrupted;
      } else {
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << when;  // done before the signal
      }
      const auto files = test::listDir(out.path());
      EXPECT_TRUE(files.empty() || files == set) << when << ": " << ::testing::PrintToString(files);
      EXPECT_TRUE(test::listDir(tmp.path()).empty())
          << when << ": left in TMPDIR: " << ::testing::PrintToString(test::listDir(tmp.path()));
    }
  }
  EXPECT_GT(interrupted, 0);  // at least one signal landed during the run
}

}  // namespace
}  // namespace speaku2
