#pragma once
// Runs the built speaku2 (SPEAKU2_BINARY) as a child process and captures its exit code,
// stdout and stderr; optionally with stderr on a pseudo-terminal (to see the progress bar).
// Shared by the CLI end-to-end tests in tests/apps/ (the one runner: no shell, so paths with
// spaces are one argument). Exit codes are apps/exit_codes.hpp's kExit* names.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "exit_codes.hpp"
#include "scratch_dir.hpp"

namespace speaku2::test {

struct CliResult {
  int exitCode = -1;   ///< exit status, or 128 + signal when killed by a signal
  std::string out;     ///< stdout
  std::string err;     ///< stderr (from the terminal when stderrTerminal)
};

/// Whether this machine can open a pseudo-terminal (some CI containers have no /dev/pts).
inline bool ptyAvailable() {
  int master = -1, slave = -1;
  if (openpty(&master, &slave, nullptr, nullptr, nullptr) != 0) return false;
  close(master);
  close(slave);
  return true;
}

/// How runCli starts the child.
struct CliSetup {
  bool stderrTerminal = false;  ///< stderr on a pty, so isatty(2) is true in the child
  std::filesystem::path workingDir;  ///< the child's current folder; empty: the test's
  std::optional<std::string> stdinText;  ///< fed through a pipe; nullopt: stdin is /dev/null
  std::filesystem::path stdoutFile;  ///< stdout goes to this file (e.g. /dev/full), not to `out`
};

/// Runs `SPEAKU2_BINARY args...` (no shell: an argument may hold spaces or quotes). With
/// stderrTerminal, stderr is the slave side of a pty, so isatty(2) is true in the child.
inline CliResult runCli(const std::vector<std::string>& args, const CliSetup& setup) {
  const bool stderrTerminal = setup.stderrTerminal;
  int outPipe[2], errPipe[2], inPipe[2] = {-1, -1};
  if (pipe(outPipe) != 0 || pipe(errPipe) != 0) throw std::runtime_error("pipe failed");
  if (setup.stdinText && pipe(inPipe) != 0) throw std::runtime_error("pipe failed");
  int ptyMaster = -1, ptySlave = -1;
  if (stderrTerminal) {
    if (openpty(&ptyMaster, &ptySlave, nullptr, nullptr, nullptr) != 0) {
      throw std::runtime_error("openpty failed");
    }
  }
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int devnull = open("/dev/null", O_RDONLY);
    dup2(setup.stdinText ? inPipe[0] : devnull, 0);
    dup2(outPipe[1], 1);
    dup2(stderrTerminal ? ptySlave : errPipe[1], 2);
    for (int fd : {outPipe[0], outPipe[1], errPipe[0], errPipe[1], inPipe[0], inPipe[1], ptyMaster, ptySlave, devnull}) {
      if (fd > 2) close(fd);
    }
    if (!setup.stdoutFile.empty()) {
      const int fd = open(setup.stdoutFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0) _exit(127);
      dup2(fd, 1);
      close(fd);
    }
    if (!setup.workingDir.empty() && chdir(setup.workingDir.c_str()) != 0) _exit(127);
    std::vector<std::string> argvStore{SPEAKU2_BINARY};
    argvStore.insert(argvStore.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : argvStore) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(outPipe[1]);
  close(errPipe[1]);
  if (stderrTerminal) close(ptySlave);
  if (setup.stdinText) {
    // Written whole before reading: the tests' stdin texts are far below a pipe's 64 KiB. A
    // child that exits unread gives EPIPE here, not a SIGPIPE that would end the test run.
    std::signal(SIGPIPE, SIG_IGN);
    close(inPipe[0]);
    for (std::size_t done = 0; done < setup.stdinText->size();) {
      const ssize_t n = write(inPipe[1], setup.stdinText->data() + done, setup.stdinText->size() - done);
      if (n <= 0) break;
      done += std::size_t(n);
    }
    close(inPipe[1]);
  }
  CliResult r;
  std::vector<pollfd> fds{{outPipe[0], POLLIN, 0}, {stderrTerminal ? ptyMaster : errPipe[0], POLLIN, 0}};
  int open = 2;
  char buf[4096];
  while (open > 0) {
    if (poll(fds.data(), fds.size(), -1) < 0) {
      if (errno == EINTR) continue;
      break;
    }
    for (std::size_t i = 0; i < fds.size(); ++i) {
      if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
      const ssize_t n = read(fds[i].fd, buf, sizeof buf);
      if (n > 0) {
        (i == 0 ? r.out : r.err).append(buf, std::size_t(n));
      } else {  // EOF, or EIO on a pty whose slave closed
        fds[i].fd = -1;
        --open;
      }
    }
  }
  close(outPipe[0]);
  close(errPipe[0]);
  if (stderrTerminal) close(ptyMaster);
  int status = 0;
  waitpid(pid, &status, 0);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

inline CliResult runCli(const std::vector<std::string>& args, bool stderrTerminal = false) {
  return runCli(args, CliSetup{.stderrTerminal = stderrTerminal});
}

/// A bundled test recording: test_audio/NAME.<ext>.
inline std::string testAudio(const std::string& file) {
  return std::string(SPEAKU2_SOURCE_DIR) + "/test_audio/" + file;
}

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

inline void spit(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

/// Names of the entries of a folder, sorted.
inline std::vector<std::string> listDir(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace speaku2::test
