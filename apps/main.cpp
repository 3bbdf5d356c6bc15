// speaku2: lip-sync keyframes for blendshape rigs from a recording and its script.
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <streambuf>

#include <unistd.h>

#include "commands.hpp"
#include "number_options.hpp"
#include "speaku2/core/interrupts.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::apps {

std::vector<Command>& commandRegistry() {
  static std::vector<Command> commands;
  return commands;
}

int& requestedExitCode() {
  static int code = kExitOk;
  return code;
}

}  // namespace speaku2::apps

namespace {

/// std::cout's buffer: writes to file descriptor 1 and keeps the system's error of the first
/// write that fails (the stdio buffer behind the default one loses it once a flush has failed).
class CheckedStdout : public std::streambuf {
 public:
  CheckedStdout() { setp(buf_, buf_ + sizeof buf_); }
  int error() const { return error_; }
  int flushAll() { return sync(); }

 protected:
  int_type overflow(int_type c) override {
    if (sync() != 0) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override {
    const char* p = pbase();
    while (p < pptr()) {
      const ssize_t n = ::write(1, p, static_cast<std::size_t>(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        if (error_ == 0) error_ = n < 0 ? errno : EIO;
        setp(buf_, buf_ + sizeof buf_);  // what could not be written is dropped, and said at exit
        return -1;
      }
      p += n;
    }
    setp(buf_, buf_ + sizeof buf_);
    return 0;
  }

 private:
  char buf_[1 << 14];
  int error_ = 0;
};

/// Flushes standard output and reports a write error on it (a full disk under `> file`,
/// /dev/full, a closed pipe's EPIPE with SIGPIPE ignored): exit 3 with the system's message, so
/// `speaku2 phonemes hello > file` on a full disk never ends with 0 and an empty file.
int checkedStdout(int code, CheckedStdout& out) {
  using namespace speaku2::apps;
  std::cout.flush();
  out.flushAll();
  if (std::fflush(stdout) != 0 && out.error() == 0) return kExitFailure;  // anything printed with stdio
  if (out.error() == 0 && std::cout) return code;
  const int err = out.error() != 0 ? out.error() : EIO;
  std::cerr << "speaku2: error: writing to standard output failed: " << std::strerror(err)
            << (err == ENOSPC ? "; free some space on that disk" : "") << "\n";
  return code == kExitOk || code == kExitPartialFailure ? kExitFailure : code;
}

int run(int argc, char** argv);

}  // namespace

int main(int argc, char** argv) {
  CheckedStdout out;
  std::streambuf* const previous = std::cout.rdbuf(&out);
  const int code = checkedStdout(run(argc, argv), out);
  speaku2::core::waitIfInterrupted();  // a Ctrl-C during the run ends it by the signal
  std::cout.rdbuf(previous);
  return code;
}

namespace {

int run(int argc, char** argv) {
  using namespace speaku2::apps;
  // Before any thread starts: Ctrl-C or a kill waits for a set of outputs being written and
  // removes the scratch folders (core/interrupts.hpp), then ends the process as before.
  speaku2::core::installInterruptHandling();
  CLI::App app{
      "Speak U2: lip-sync keyframes for a face rig's mouth blendshapes from a speech recording "
      "and its script.",
      "speaku2"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "speaku2 0.1.0");
  auto& commands = commandRegistry();
  std::sort(commands.begin(), commands.end(),
            [](const Command& a, const Command& b) { return a.order < b.order; });
  for (const auto& c : commands) c.install(app);
  refuseEmptyValues(app);
  // CLI11 answers an unknown first word with "A subcommand is required": name it instead.
  if (argc > 1 && argv[1][0] != '-' && app.get_subcommands({}).size() > 0) {
    bool known = false;
    std::string names;
    for (const auto* sub : app.get_subcommands({})) {
      known = known || sub->check_name(argv[1]);
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "speaku2: error: unknown command '" << argv[1] << "'; the commands are " << names
                << " (speaku2 --help)\n";
      return kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version are ParseErrors with code 0; every real CLI11 error (unknown
    // option, missing value, failed validator, missing file argument) is a usage error.
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  } catch (const speaku2::InvalidArgument& e) {
    std::cerr << "speaku2: error: " << e.what() << "\n";
    return kExitUsage;
  } catch (const speaku2::InputError& e) {
    std::cerr << "speaku2: error: " << e.what() << "\n";
    return kExitInputError;
  } catch (const speaku2::Error& e) {
    std::cerr << "speaku2: error: " << e.what() << "\n";
    return kExitFailure;
  } catch (const std::exception& e) {
    std::cerr << "speaku2: internal error: " << e.what()
              << "\nPlease report this with the command line and input files.\n";
    return kExitFailure;
  }
  return requestedExitCode();
}

}  // namespace
