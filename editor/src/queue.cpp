// The review queue of `speaku2 edit OUTDIR`: which takes a finished sync or batch folder holds,
// where their audio and script are, and which to look at first.
#include <algorithm>
#include <fstream>
#include <map>

#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/editor/server.hpp"
#include "speaku2/pipeline/batch.hpp"
#include "speaku2/pipeline/timing_history.hpp"

namespace speaku2::editor {
namespace fs = std::filesystem;

QueueEntry queueEntry(const TakeSource& source) {
  QueueEntry e;
  e.name = source.name;
  const fs::path p = source.outDir / source.name;
  std::ifstream in(p.parent_path() / (p.filename().string() + ".review.tsv"));
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const std::size_t a = line.find('\t'), b = line.find('\t', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    const std::string issue = line.substr(a + 1, b - a - 1);
    ++e.words;
    if (issue == "mismatch") ++e.mismatches;
    if (issue == "low-confidence") ++e.lowConfidence;
  }
  return e;
}

namespace {

/// Audio paths by output name from a batch summary in `outDir`, when there is one.
std::map<std::string, std::string> batchAudio(const fs::path& outDir) {
  std::map<std::string, std::string> out;
  for (const char* file : {"batch-summary.tsv", "batch-summary.json"}) {
    std::error_code ec;
    if (!fs::is_regular_file(outDir / file, ec)) continue;
    const auto summary = pipeline::parseSummary(core::readTextFile(outDir / file), (outDir / file).string());
    for (const auto& r : summary.records) {
      if (r.status == "ok" && !r.audio.empty()) out[r.name] = r.audio;
    }
    break;
  }
  return out;
}

/// A path as a batch summary gave it: as it is (relative to where batch ran, usually here),
/// else relative to the output folder and its parent.
fs::path findAudio(const std::string& given, const fs::path& outDir) {
  std::error_code ec;
  for (const fs::path& p : {fs::path(given), outDir / given, outDir.parent_path() / given}) {
    if (fs::is_regular_file(p, ec)) return p;
  }
  return {};
}

}  // namespace

std::vector<TakeSource> findTakes(const fs::path& outDir) {
  std::error_code ec;
  if (!fs::is_directory(outDir, ec)) {
    throw InputError("edit: " + outDir.string() + " is not a folder; give the -o folder of a sync or batch run");
  }
  std::vector<std::string> names;
  for (auto it = fs::recursive_directory_iterator(outDir, fs::directory_options::skip_permission_denied, ec);
       it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path& p = it->path();
    const std::string file = p.filename().string();
    static const std::string kSuffix = ".history.tsv";
    if (p.parent_path().filename() != ".speaku2" || file.size() <= kSuffix.size() ||
        file.compare(file.size() - kSuffix.size(), kSuffix.size(), kSuffix) != 0) {
      continue;
    }
    const fs::path folder = p.parent_path().parent_path().lexically_relative(outDir);
    const std::string stem = file.substr(0, file.size() - kSuffix.size());
    names.push_back(folder == "." || folder.empty() ? stem : (folder / stem).generic_string());
  }
  if (names.empty()) {
    throw InputError("edit: " + outDir.string() +
                     " holds no take (no .speaku2/NAME.history.tsv): give the -o folder of a sync or "
                     "batch run, or open a recording with speaku2 edit AUDIO --script TEXT -o OUTDIR");
  }
  const auto audioByName = batchAudio(outDir);
  std::vector<TakeSource> takes;
  for (const auto& name : names) {
    if (auto record = readTakeRecord(outDir, name)) {
      takes.push_back(std::move(*record));
      continue;
    }
    TakeSource s;
    s.outDir = outDir;
    s.name = name;
    const auto it = audioByName.find(name);
    if (it != audioByName.end()) s.audioPath = findAudio(it->second, outDir);
    if (s.audioPath.empty()) {
      throw InputError("edit: " + outDir.string() + ": the recording of '" + name +
                       "' is unknown (no batch summary names it and the editor has not opened it); open it "
                       "once with speaku2 edit AUDIO --script TEXT -o " + outDir.string() +
                       (name.find('/') == std::string::npos ? "" : " --name " + name));
    }
    // The script: the audio's same-named .txt (a batch folder's pairing), else the words the
    // take was aligned with, which are the script's words in order.
    fs::path script = s.audioPath;
    script.replace_extension(".txt");
    if (fs::is_regular_file(script, ec)) {
      s.scriptText = core::readTextFile(script);
      s.scriptName = script.string();
    } else {
      const auto history = pipeline::readTimingHistory(pipeline::timingHistoryPath(outDir, name));
      for (const auto& w : history.back().words) s.scriptText += (s.scriptText.empty() ? "" : " ") + w.text;
      s.scriptName = name + " (words of its latest run)";
    }
    takes.push_back(std::move(s));
  }
  std::vector<std::pair<QueueEntry, TakeSource>> ranked;
  for (auto& t : takes) ranked.emplace_back(queueEntry(t), std::move(t));
  std::stable_sort(ranked.begin(), ranked.end(), [](const auto& a, const auto& b) {
    if (a.first.mismatches != b.first.mismatches) return a.first.mismatches > b.first.mismatches;
    if (a.first.lowConfidence != b.first.lowConfidence) return a.first.lowConfidence > b.first.lowConfidence;
    return a.first.name < b.first.name;
  });
  std::vector<TakeSource> out;
  for (auto& r : ranked) out.push_back(std::move(r.second));
  return out;
}

}  // namespace speaku2::editor
