// editor::Take: a take's state in the browser editor, loaded, shown and saved through the
// pipeline (Session::run with a corrections file, Session::align, Session::animate).
#include "speaku2/editor/take.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "analysis.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/core/scratch.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/timing_io.hpp"
#include "speaku2/formats/format.hpp"
#include "speaku2/pipeline/review.hpp"
#include "speaku2/pipeline/timing_history.hpp"

namespace speaku2::editor {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// OUTDIR/NAME's folder and NAME's last part: sync writes OUTDIR/scene1/.speaku2/take1.* for
/// the name scene1/take1.
std::pair<fs::path, std::string> folderAndStem(const fs::path& outDir, const std::string& name) {
  const fs::path p = outDir / name;
  return {p.parent_path(), p.filename().string()};
}

/// The review rows of the latest run, by word: NAME.review.tsv's issue, note, confidence,
/// source and edit columns (docs/corrections.md), read back.
struct WordReview {
  std::string issue = "ok";
  std::string note;
  double confidence = 1.0;
  std::string source;
  std::string edit = "aligned";
};

std::vector<WordReview> reviewOf(const std::vector<pipeline::ReviewRow>& rows, std::size_t words) {
  std::vector<WordReview> out(words);
  for (const auto& r : rows) {
    if (!r.wordIndex || *r.wordIndex >= words) continue;
    auto& w = out[*r.wordIndex];
    w.issue = r.issue == pipeline::ReviewIssue::Mismatch        ? "mismatch"
              : r.issue == pipeline::ReviewIssue::LowConfidence ? "low-confidence"
                                                                : "ok";
    w.note = r.note;
    w.confidence = r.confidence;
    w.source = r.source;
    w.edit = r.edit;
  }
  return out;
}

/// NAME.review.tsv as written by formatReviewTsv(): rank issue word start end confidence
/// source edit word_index note. Rows that do not parse are skipped (the file is advisory).
std::vector<WordReview> readReviewTsv(const fs::path& path, std::size_t words) {
  std::vector<WordReview> out(words);
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::size_t at = 0;
    while (true) {
      const std::size_t tab = line.find('\t', at);
      cells.push_back(line.substr(at, tab == std::string::npos ? std::string::npos : tab - at));
      if (tab == std::string::npos) break;
      at = tab + 1;
    }
    if (cells.size() < 9 || cells[8] == "-") continue;
    const long index = std::strtol(cells[8].c_str(), nullptr, 10) - 1;
    if (index < 0 || std::size_t(index) >= words) continue;
    auto& w = out[std::size_t(index)];
    w.issue = cells[1];
    w.confidence = std::strtod(cells[5].c_str(), nullptr);
    w.source = cells[6];
    w.edit = cells[7];
    w.note = cells.size() > 9 ? cells[9] : "";
  }
  return out;
}

/// RIFF/WAVE, 16-bit PCM mono.
std::string wavBytes(const audio::Signal& s) {
  const std::uint32_t dataBytes = std::uint32_t(s.samples.size() * 2);
  std::string out;
  out.reserve(44 + dataBytes);
  const auto u32 = [&](std::uint32_t v) { for (int i = 0; i < 4; ++i) out += char((v >> (8 * i)) & 0xff); };
  const auto u16 = [&](std::uint16_t v) { out += char(v & 0xff); out += char(v >> 8); };
  out += "RIFF";
  u32(36 + dataBytes);
  out += "WAVEfmt ";
  u32(16);
  u16(1);  // PCM
  u16(1);  // mono
  u32(std::uint32_t(s.sampleRateHz));
  u32(std::uint32_t(s.sampleRateHz) * 2);
  u16(2);
  u16(16);
  out += "data";
  u32(dataBytes);
  for (float x : s.samples) {
    const auto v = std::int16_t(std::lround(std::clamp(x, -1.0f, 1.0f) * 32767.0f));
    u16(std::uint16_t(v));
  }
  return out;
}

/// pipeline::Session is made to be used by one thread at a time (batch gives each worker its
/// own); the server answers requests for different takes on different threads.
std::mutex& sessionMutex() {
  static std::mutex m;
  return m;
}

/// Syncs the take through `session` (one session call at a time), with `corrections` if any:
/// the outputs written, and what the keys were made from in SyncResult::aligned.
pipeline::SyncResult syncTake(const pipeline::Session& session, const TakeSource& source,
                              std::optional<fs::path> corrections) {
  pipeline::SyncRequest req;
  req.audioPath = source.audioPath;
  req.scriptText = source.scriptText;
  req.scriptName = source.scriptName;
  req.outDir = source.outDir;
  req.outputName = source.name;
  req.correctionsPath = std::move(corrections);
  std::lock_guard sessionLock(sessionMutex());
  try {
    return session.run(req);
  } catch (const pipeline::ScriptWordError& e) {  // the user ran edit
    throw InputError(e.message("edit"));
  } catch (const pipeline::SettingRefused& e) {
    e.rethrowIn(pipeline::SettingWords{"edit", {}});
  }
}

}  // namespace

struct Take::Caches {
  std::vector<WordReview> review;
  std::vector<std::pair<double, double>> alignerTimes;  // per word: where the aligner had it
  std::map<std::string, std::string> keys;              // strategy -> keys JSON
  std::map<std::string, std::unique_ptr<pipeline::Session>> strategySessions;
  std::string glb;
  std::string peaks, spectrogram, wav;
  std::vector<double> onsets;
};

TakeFiles takeFiles(const fs::path& outDir, const std::string& name) {
  const auto [folder, stem] = folderAndStem(outDir, name);
  return {folder / (stem + ".edit.json"), folder / ".speaku2" / (stem + ".edit-recovery.json"),
          folder / ".speaku2" / (stem + ".edit-source.json")};
}

void writeTakeRecord(const TakeSource& source) {
  const json doc = {{"format", "speaku2.edit-source"},
                    {"version", 1},
                    {"audio", fs::absolute(source.audioPath).lexically_normal().string()},
                    {"script", source.scriptText},
                    {"script_name", source.scriptName}};
  core::writeFilesAtomically({{takeFiles(source.outDir, source.name).record, doc.dump(2) + "\n"}},
                             /*createFolders=*/true);
}

std::optional<TakeSource> readTakeRecord(const fs::path& outDir, const std::string& name) {
  const fs::path path = takeFiles(outDir, name).record;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return std::nullopt;
  const std::string text = core::readTextFile(path);
  const json doc = json::parse(text, nullptr, false);
  if (doc.is_discarded() || !doc.is_object() || !doc.contains("audio") || !doc["audio"].is_string() ||
      !doc.contains("script") || !doc["script"].is_string()) {
    throw InputError("edit: " + path.string() +
                     " is damaged (not the editor's record of the take's audio and script); delete it "
                     "and open the take with speaku2 edit AUDIO --script TEXT -o OUTDIR");
  }
  TakeSource s;
  s.audioPath = doc["audio"].get<std::string>();
  s.scriptText = doc["script"].get<std::string>();
  s.scriptName = doc.value("script_name", std::string("script"));
  s.outDir = outDir;
  s.name = name;
  return s;
}

Take::Take(const pipeline::Session& session, TakeSource source)
    : session_(session), source_(std::move(source)), files_(takeFiles(source_.outDir, source_.name)),
      caches_(std::make_unique<Caches>()) {}

Take::~Take() = default;

bool Take::isOpen() const { return open_; }

void Take::loadSignal() {
  if (!signal_) signal_ = audio::loadAudio(source_.audioPath);
}

void Take::rebuildPreview(pipeline::AlignOutcome aligned) {
  current_ = std::move(aligned);
  caches_->keys.clear();
  caches_->glb.clear();
  // Where the aligner had each word: its times in the latest recorded run that did not lock it
  // as corrected (what putting a word back there means to planCorrections: undo).
  const auto history = pipeline::readTimingHistory(pipeline::timingHistoryPath(source_.outDir, source_.name));
  caches_->alignerTimes.assign(current_.chart.words.size(), {-1.0, -1.0});
  for (std::size_t i = 0; i < current_.chart.words.size(); ++i) {
    for (auto run = history.rbegin(); run != history.rend(); ++run) {
      if (run->words.size() != current_.chart.words.size()) continue;
      if (run->edits.size() == run->words.size() && run->edits[i] == pipeline::WordEdit::Corrected) continue;
      caches_->alignerTimes[i] = {run->words[i].startSec, run->words[i].endSec};
      break;
    }
  }
}

void Take::open() {
  std::lock_guard lock(mutex_);
  if (open_) return;
  const fs::path historyPath = pipeline::timingHistoryPath(source_.outDir, source_.name);
  std::error_code ec;
  const auto [folder, stem] = folderAndStem(source_.outDir, source_.name);
  if (!fs::exists(historyPath, ec)) {
    auto result = syncTake(session_, source_, std::nullopt);
    caches_->review = reviewOf(pipeline::buildReview(result.chart, nullptr), result.chart.words.size());
    rebuildPreview(std::move(result.aligned));
  } else {
    // The latest outputs' timing, locked: every word kept where that run put it (its phones are
    // aligned again inside the words), nothing written.
    fs::path chartFile = folder / (stem + ".words.tsv");
    std::optional<fs::path> scratch;
    if (!fs::is_regular_file(chartFile, ec)) chartFile = folder / (stem + ".chart.json");
    if (!fs::is_regular_file(chartFile, ec)) {
      const auto history = pipeline::readTimingHistory(historyPath);
      core::TimingChart chart;
      for (const auto& w : history.back().words) {
        core::TimedWord t;
        t.text = w.text;
        t.startSec = w.startSec;
        t.endSec = w.endSec;
        chart.words.push_back(t);
      }
      scratch = core::temporaryName(folder / ".speaku2", "history.json");
      core::writeFileAtomically(*scratch, core::formatJsonChart(chart));
      chartFile = *scratch;
    }
    auto aligned = [&] {
      std::lock_guard sessionLock(sessionMutex());
      return session_.align(source_.audioPath, source_.scriptText, source_.scriptName, chartFile, historyPath);
    }();
    if (scratch) fs::remove(*scratch, ec);
    plan_ = aligned.corrections;
    const fs::path reviewTsv = folder / (stem + ".review.tsv");
    caches_->review = fs::is_regular_file(reviewTsv, ec)
                          ? readReviewTsv(reviewTsv, aligned.chart.words.size())
                          : reviewOf(pipeline::buildReview(aligned.chart, nullptr), aligned.chart.words.size());
    rebuildPreview(std::move(aligned));
  }
  writeTakeRecord(source_);
  // What the page asks for first, ready before it asks.
  loadSignal();
  caches_->onsets = energyOnsets(*signal_);
  caches_->peaks = peakBins(*signal_, kPeakBinSamples);
  open_ = true;
}

std::string Take::stateJson() {
  open();
  std::lock_guard lock(mutex_);
  loadSignal();
  json words = json::array();
  const auto& chart = current_.chart;
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const auto& w = chart.words[i];
    const auto& r = caches_->review[i];
    json jw = {{"text", w.text},
               {"start", w.startSec},
               {"end", w.endSec},
               {"confidence", r.confidence},
               {"flagged", r.issue == "mismatch"},
               {"issue", r.issue},
               {"note", r.note},
               {"source", r.source},
               {"edit", r.edit},
               {"locked", r.edit == "corrected"},
               {"emotion", w.emotion},
               {"alignerStart", caches_->alignerTimes[i].first},
               {"alignerEnd", caches_->alignerTimes[i].second}};
    jw["dominance"] = w.dominance ? json(*w.dominance) : json(nullptr);
    words.push_back(std::move(jw));
  }
  json phones = json::array();
  for (const auto& p : chart.phones) {
    phones.push_back({{"phone", p.phone}, {"start", p.startSec}, {"end", p.endSec}, {"word", p.wordIndex}});
  }
  json doc = {{"name", source_.name},
              {"audio", source_.audioPath.filename().string()},
              {"audioSec", signal_->durationSec()},
              {"sampleRateHz", signal_->sampleRateHz},
              {"peakBinSamples", kPeakBinSamples},
              {"fps", session_.options().fps},
              {"strategy", session_.options().strategy},
              {"strategies", core::keyframeStrategyNames()},
              {"emotions", core::knownEmotions()},
              {"formats", session_.options().formats},
              {"aligner", current_.alignerUsed},
              {"words", std::move(words)},
              {"phones", std::move(phones)},
              {"onsets", caches_->onsets},
              {"diagnostics", current_.diagnostics},
              {"correctionsFile", files_.corrections.filename().string()}};
  std::error_code ec;
  if (fs::is_regular_file(files_.recovery, ec)) {
    const json recovery = json::parse(core::readTextFile(files_.recovery), nullptr, false);
    doc["recovery"] = recovery.is_discarded() ? json(nullptr) : recovery;
  } else {
    doc["recovery"] = nullptr;
  }
  return doc.dump();
}

std::string Take::keysJson(const std::string& strategy) {
  open();
  std::lock_guard lock(mutex_);
  if (auto it = caches_->keys.find(strategy); it != caches_->keys.end()) return it->second;
  const auto names = core::keyframeStrategyNames();
  if (std::find(names.begin(), names.end(), strategy) == names.end()) {
    throw InvalidArgument("edit: unknown strategy '" + strategy + "'; the strategies are " + core::joined(names, ", "));
  }
  const pipeline::Session* keyer = &session_;
  if (strategy != session_.options().strategy) {
    auto& other = caches_->strategySessions[strategy];
    if (!other) {
      auto options = session_.options();
      options.strategy = strategy;
      options.dominance.reset();  // each strategy's own default, as `sync --strategy` would
      options.progress = false;
      other = std::make_unique<pipeline::Session>(options);
    }
    keyer = other.get();
  }
  std::lock_guard sessionLock(sessionMutex());
  return caches_->keys[strategy] = core::formatKeysJson(keyer->animate(current_));
}

std::string Take::headGlb() {
  open();
  std::lock_guard lock(mutex_);
  if (!caches_->glb.empty()) return caches_->glb;
  formats::ExportContext context;
  {
    std::lock_guard sessionLock(sessionMutex());
    context = session_.exportContext(current_, session_.animate(current_), source_.audioPath, source_.name);
  }
  const auto files = formats::renderFormats(context, formats::selectFormats("glb"), source_.outDir);
  return caches_->glb = files.at(0).second;
}

std::string Take::playbackWav() {
  std::lock_guard lock(mutex_);
  if (caches_->wav.empty()) {
    constexpr int kMaxPlaybackRateHz = 48000;  // what every browser plays; more only costs memory
    const auto info = audio::probeAudio(source_.audioPath);
    const int rate = std::clamp(info.sampleRateHz, audio::kAnalysisRateHz, kMaxPlaybackRateHz);
    caches_->wav = wavBytes(audio::loadAudio(source_.audioPath, rate));
  }
  return caches_->wav;
}

std::string Take::peaks() {
  std::lock_guard lock(mutex_);
  loadSignal();
  if (caches_->peaks.empty()) caches_->peaks = peakBins(*signal_, kPeakBinSamples);
  return caches_->peaks;
}

std::string Take::spectrogram() {
  std::lock_guard lock(mutex_);
  loadSignal();
  if (caches_->spectrogram.empty()) caches_->spectrogram = spectrogramBytes(*signal_);
  return caches_->spectrogram;
}

SaveResult Take::save(const std::vector<EditedWord>& words, const std::vector<EditedPhone>& phones) {
  open();
  std::lock_guard lock(mutex_);
  loadSignal();
  const auto t0 = std::chrono::steady_clock::now();
  const auto& chart = current_.chart;
  if (words.size() != chart.words.size()) {
    throw InputError("edit: save: " + std::to_string(words.size()) + " words sent, the take has " +
                     std::to_string(chart.words.size()) + "; reload the page");
  }
  const double audioSec = signal_->durationSec();
  core::TimingChart edited;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const auto& e = words[i];
    core::TimedWord w;
    w.text = chart.words[i].text;
    w.startSec = e.startSec;
    w.endSec = e.endSec;
    const std::string who = "edit: save: word " + std::to_string(i + 1) + " '" + w.text + "'";
    if (!std::isfinite(e.startSec) || !std::isfinite(e.endSec) || e.startSec < 0 || e.endSec < e.startSec ||
        e.endSec > audioSec + 1e-3) {
      throw InputError(who + ": times " + core::fixedDecimals(e.startSec, 3) + "-" + core::fixedDecimals(e.endSec, 3) +
                       " s must lie inside the recording (0-" + core::fixedDecimals(audioSec, 3) +
                       " s), end not before start");
    }
    w.endSec = std::min(w.endSec, audioSec);
    if (e.dominance && !(*e.dominance >= 0.0 && *e.dominance <= 1.0)) {
      throw InputError(who + ": dominance " + core::fixedDecimals(*e.dominance, 2) + " is not in [0, 1]");
    }
    w.dominance = e.dominance;
    const auto emotion = core::canonicalEmotion(e.emotion);
    if (!emotion) {
      throw InputError(who + ": unknown emotion '" + e.emotion + "'; the emotions are " +
                       core::joined(core::knownEmotions(), ", "));
    }
    w.emotion = *emotion;
    edited.words.push_back(std::move(w));
  }
  if (!phones.empty() && phones.size() != chart.phones.size()) {
    throw InputError("edit: save: " + std::to_string(phones.size()) + " phones sent, the take has " +
                     std::to_string(chart.phones.size()) + "; reload the page");
  }
  for (std::size_t i = 0; i < phones.size(); ++i) {
    core::TimedPhone p = chart.phones[i];
    const auto& e = phones[i];
    if (!std::isfinite(e.startSec) || !std::isfinite(e.endSec) || e.startSec < 0 || e.endSec < e.startSec ||
        e.endSec > audioSec + 1e-3) {
      throw InputError("edit: save: phone " + std::to_string(i + 1) + " '" + p.phone + "': times " +
                       core::fixedDecimals(e.startSec, 3) + "-" + core::fixedDecimals(e.endSec, 3) +
                       " s must lie inside the recording, end not before start");
    }
    p.startSec = e.startSec;
    p.endSec = std::min(e.endSec, audioSec);
    edited.phones.push_back(p);
  }
  core::roundTimesToMicrosecond(edited);
  core::writeFilesAtomically({{files_.corrections, core::formatJsonChart(edited)}}, /*createFolders=*/true);

  auto result = syncTake(session_, source_, files_.corrections);

  plan_ = result.corrections;
  caches_->review = reviewOf(pipeline::buildReview(result.chart, plan_ ? &*plan_ : nullptr), result.chart.words.size());
  rebuildPreview(std::move(result.aligned));
  std::error_code ec;
  fs::remove(files_.recovery, ec);

  SaveResult out;
  out.written = result.written;
  out.diagnostics = result.diagnostics;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

void Take::writeRecovery(const std::string& text) {
  core::writeFilesAtomically({{files_.recovery, text}}, /*createFolders=*/true);
}

void Take::removeRecovery() {
  std::error_code ec;
  fs::remove(files_.recovery, ec);
}

}  // namespace speaku2::editor
