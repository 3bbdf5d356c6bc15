// The timing history of an output name (see timing_history.hpp).
#include "speaku2/pipeline/timing_history.hpp"

#include <cmath>
#include <system_error>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/timing.hpp"

namespace speaku2::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr const char* kHistoryDir = ".speaku2";
constexpr const char* kColumns = "run\tfps\tword\tstart\tend\tedit\tphones";
// A history written before phones were recorded has no phones column.
constexpr const char* kColumnsWithoutPhones = "run\tfps\tword\tstart\tend\tedit";
// The words TSV writes seconds rounded to the microsecond; the history keeps the same.
constexpr int kSecondsDecimals = 6;

std::optional<double> number(const std::string& s) {
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used == s.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  return std::nullopt;
}

// One word's phones as the phones column holds them: "N 0.100000 0.150000,UW 0.150000 0.200000".
std::string phonesCell(const std::vector<core::TimedPhone>& phones, std::size_t word) {
  std::string out;
  for (const auto& p : phones) {
    if (p.wordIndex != int(word)) continue;
    if (!out.empty()) out += ",";
    out += core::tsvCell(p.phone) + " " + core::fixedDecimals(p.startSec, kSecondsDecimals) + " " +
           core::fixedDecimals(p.endSec, kSecondsDecimals);
  }
  return out;
}

// The lines of one run without its run number: what two runs are compared by.
std::string runBody(const TimingRecord& r) {
  std::string out;
  char fps[32];
  std::snprintf(fps, sizeof fps, "%.6g", r.fps);
  for (std::size_t i = 0; i < r.words.size(); ++i) {
    const auto& w = r.words[i];
    out += std::string(fps) + "\t" + core::tsvCell(w.text) + "\t" +
           core::fixedDecimals(w.startSec, kSecondsDecimals) + "\t" +
           core::fixedDecimals(w.endSec, kSecondsDecimals) + "\t" +
           std::string(toString(i < r.edits.size() ? r.edits[i] : WordEdit::Aligned)) + "\t" +
           phonesCell(r.phones, i) + "\n";
  }
  return out;
}

// Parses a phones cell (phonesCell()) for word `word`; nullopt when it is malformed.
std::optional<std::vector<core::TimedPhone>> parsePhonesCell(const std::string& cell, std::size_t word) {
  std::vector<core::TimedPhone> out;
  std::size_t pos = 0;
  while (pos < cell.size()) {
    std::size_t comma = cell.find(',', pos);
    if (comma == std::string::npos) comma = cell.size();
    const std::string item = cell.substr(pos, comma - pos);
    pos = comma + 1;
    const std::size_t a = item.find(' ');
    const std::size_t b = a == std::string::npos ? a : item.find(' ', a + 1);
    if (a == 0 || b == std::string::npos) return std::nullopt;
    core::TimedPhone p;
    p.phone = item.substr(0, a);
    const auto start = number(item.substr(a + 1, b - a - 1));
    const auto end = number(item.substr(b + 1));
    if (!start || !end || *start < 0 || *end < *start || *end > core::kMaxChartSec) return std::nullopt;
    p.startSec = *start;
    p.endSec = *end;
    p.wordIndex = int(word);
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

fs::path timingHistoryPath(const fs::path& outDir, const std::string& name) {
  // Next to NAME's files, in the folder they are in: where batch (OUTDIR/scene1 for a line
  // named scene1/take1) and keys (the chart's folder) look for it too.
  const fs::path files = outDir / name;
  return files.parent_path() / kHistoryDir / (files.filename().string() + ".history.tsv");
}

std::string formatTimingHistory(const TimingHistory& history) {
  std::string out =
      "# speaku2 timing history: the word timings sync wrote under this name, oldest run first.\n"
      "# sync --corrections compares a corrections file with them to tell which words you\n"
      "# changed (docs/corrections.md). Written by speaku2; deleting it is safe.\n";
  out += std::string(kColumns) + "\n";
  for (const auto& r : history) {
    const std::string body = runBody(r);
    std::size_t pos = 0;
    while (pos < body.size()) {
      const std::size_t nl = body.find('\n', pos);
      out += std::to_string(r.run) + "\t" + body.substr(pos, nl - pos + 1);
      pos = nl + 1;
    }
  }
  return out;
}

TimingHistory parseTimingHistory(std::string_view text, std::string_view sourceName) {
  TimingHistory history;
  for (const core::TextLine& numbered : core::splitLines(text)) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
    const std::size_t lineNo = numbered.number;
    const std::string_view line = numbered.text;
    if (line.empty() || line.front() == '#' || line == kColumns || line == kColumnsWithoutPhones) continue;
    const auto bad = [&](const std::string& what) {
      return InputError("history: " + std::string(sourceName) + ": line " + std::to_string(lineNo) +
                        ": " + what);
    };
    const auto cols = core::splitTabs(line);
    if (cols.size() != 6 && cols.size() != 7) {
      throw bad("expected " + std::string(kColumns) + " (7 tab-separated columns), found " +
                std::to_string(cols.size()));
    }
    const auto run = number(cols[0]);
    const auto fps = number(cols[1]);
    const auto start = number(cols[3]);
    const auto end = number(cols[4]);
    const auto edit = wordEditFromString(cols[5]);
    // A run number an int holds with room for the next (99999999999999999999 was read as
    // INT_MIN and written back as runs the next read refused).
    if (!run || *run < 1 || *run > 1e9 || std::floor(*run) != *run) throw bad("run '" + cols[0] + "' is not a run number");
    if (!fps || !(*fps >= core::kMinFps && *fps <= core::kMaxFps)) throw bad("fps '" + cols[1] + "' is not a frame rate");
    if (!start || !end || *start < 0 || *end < *start || *end > core::kMaxChartSec) {
      throw bad("times '" + cols[3] + "', '" + cols[4] + "' are not a start and an end in seconds");
    }
    if (!edit) throw bad("edit '" + cols[5] + "' is not one of aligned, corrected, kept, realigned, added, retyped");
    if (history.empty() || history.back().run != int(*run)) {
      if (!history.empty() && int(*run) < history.back().run) throw bad("runs are out of order");
      history.push_back({int(*run), *fps, {}, {}});
    }
    core::TimedWord w;
    w.text = cols[2];
    w.startSec = *start;
    w.endSec = *end;
    const std::size_t index = history.back().words.size();
    if (cols.size() == 7) {
      const auto phones = parsePhonesCell(cols[6], index);
      if (!phones) throw bad("phones '" + cols[6] + "' are not PHONE START END items separated by commas");
      auto& all = history.back().phones;
      all.insert(all.end(), phones->begin(), phones->end());
    }
    history.back().words.push_back(std::move(w));
    history.back().edits.push_back(*edit);
  }
  return history;
}

TimingHistory readTimingHistory(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return {};
  try {
    return parseTimingHistory(core::readTextFile(path), path.string());
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + "; delete " + path.string() +
                     " (speaku2 writes it) and run sync without --corrections again");
  }
}

std::optional<std::string> updatedTimingHistory(const fs::path& path, TimingRecord record) {
  TimingHistory history;
  try {
    history = readTimingHistory(path);
  } catch (const InputError&) {
    history.clear();  // a damaged history only loses what it would have been compared with
  }
  const std::string body = runBody(record);
  for (const auto& r : history) {
    if (runBody(r) == body) return std::nullopt;  // the same timing again: nothing new to compare with
  }
  record.run = history.empty() ? 1 : history.back().run + 1;
  history.push_back(std::move(record));
  if (history.size() > kMaxTimingRecords) {
    history.erase(history.begin(), history.end() - std::ptrdiff_t(kMaxTimingRecords));
  }
  // The folder is made with the run's files (core::writeFilesAtomically); a file in its place
  // is said here, before anything is written.
  std::error_code ec;
  if (fs::exists(path.parent_path(), ec) && !fs::is_directory(path.parent_path(), ec)) {
    throw InputError("sync: cannot create " + path.parent_path().string() +
                     ": a file has its name; check the output folder's permissions");
  }
  return formatTimingHistory(history);
}

void recordTiming(const fs::path& path, TimingRecord record) {
  if (const auto text = updatedTimingHistory(path, std::move(record))) {
    core::writeFilesAtomically({{path, *text}}, /*createFolders=*/true);
  }
}

}  // namespace speaku2::pipeline
