#pragma once
// Helpers for the batch tests: real clips from test_audio/ copied into a test's ScratchDir
// (scratch_dir.hpp). The CLI is run with run_cli.hpp.
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "speaku2/pipeline/batch.hpp"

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

/// Options for a quick batch: the energy aligner, words and chart only, no progress lines.
inline BatchOptions fastOptions(const std::filesystem::path& out) {
  BatchOptions o;
  o.sync.aligner = "energy";
  o.sync.formats = {"words", "chart"};
  o.outDir = out;
  o.progress = ProgressMode::None;
  return o;
}

/// The summary's record of the line `name` (throws when there is none).
inline const BatchRecord& rec(const BatchSummary& s, const std::string& name) {
  for (const auto& r : s.records) {
    if (r.name == name) return r;
  }
  throw std::runtime_error("no record " + name);
}

/// A record's notes, one a line.
inline std::string notes(const BatchRecord& r) {
  std::string all;
  for (const auto& n : r.notes) all += n + "\n";
  return all;
}

}  // namespace speaku2::pipeline::testing
