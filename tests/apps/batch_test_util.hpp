#pragma once
// Helpers for the batch tests: a scratch folder per test with real clips from test_audio/.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

namespace speaku2::pipeline::testing {

inline std::filesystem::path testAudio(const std::string& file) {
  return std::filesystem::path(SPEAKU2_SOURCE_DIR) / "test_audio" / file;
}

/// A fresh, empty folder under the temp directory, of a fixed name (left behind when a test
/// fails). Only corrections_cli_test.cpp still uses it; every other test takes a ScratchDir
/// (scratch_dir.hpp).
inline std::filesystem::path scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("speaku2_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writeText(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

/// Copies test_audio/<clip>.wav and .txt to dir/<name>.wav and .txt.
inline void addClip(const std::filesystem::path& dir, const std::string& clip, const std::string& name) {
  std::filesystem::create_directories((dir / name).parent_path());
  std::filesystem::copy_file(testAudio(clip + ".wav"), dir / (name + ".wav"),
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(testAudio(clip + ".txt"), dir / (name + ".txt"),
                             std::filesystem::copy_options::overwrite_existing);
}

struct CliRun {
  int exitCode;
  std::string out;  ///< stdout and stderr, interleaved
};

/// Runs the shell command `cmd` with stderr merged into stdout. Only corrections_cli_test.cpp
/// still uses it (a path with a space breaks it); the CLI tests run speaku2 with run_cli.hpp.
inline CliRun runShell(const std::string& cmd) {
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int status = pclose(p);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

/// Runs `SPEAKU2_BINARY args` through the shell with stderr merged into stdout.
inline CliRun runSpeaku2(const std::string& args) { return runShell(std::string(SPEAKU2_BINARY) + " " + args); }

}  // namespace speaku2::pipeline::testing
