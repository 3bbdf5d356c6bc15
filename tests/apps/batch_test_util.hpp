#pragma once
// Helpers for the batch tests: real clips from test_audio/ copied into a test's ScratchDir
// (scratch_dir.hpp). The CLI is run with run_cli.hpp.
#include <filesystem>
#include <fstream>
#include <string>

namespace speaku2::pipeline::testing {

inline std::filesystem::path testAudio(const std::string& file) {
  return std::filesystem::path(SPEAKU2_SOURCE_DIR) / "test_audio" / file;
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

}  // namespace speaku2::pipeline::testing
