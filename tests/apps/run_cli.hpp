#pragma once
// Runs the built speaku2 (SPEAKU2_BINARY) as a child process and captures its exit code,
// stdout and stderr; optionally with stderr on a pseudo-terminal (to see the progress bar).
// Shared by the CLI end-to-end tests in tests/apps/.
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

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

/// Runs `SPEAKU2_BINARY args...`. With stderrTerminal, stderr is the slave side of a pty, so
/// isatty(2) is true in the child. stdin is /dev/null.
inline CliResult runCli(const std::vector<std::string>& args, bool stderrTerminal = false) {
  int outPipe[2], errPipe[2];
  if (pipe(outPipe) != 0 || pipe(errPipe) != 0) throw std::runtime_error("pipe failed");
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
    dup2(devnull, 0);
    dup2(outPipe[1], 1);
    dup2(stderrTerminal ? ptySlave : errPipe[1], 2);
    for (int fd : {outPipe[0], outPipe[1], errPipe[0], errPipe[1], ptyMaster, ptySlave, devnull}) {
      if (fd > 2) close(fd);
    }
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

/// A fresh, empty folder under the temp dir, removed with its contents at scope exit.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            ("speaku2-" + tag + "-" + std::to_string(getpid()) + "-" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::permissions(path_, std::filesystem::perms::owner_all,
                                 std::filesystem::perm_options::add, ec);
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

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
