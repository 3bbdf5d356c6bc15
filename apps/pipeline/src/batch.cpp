// runBatch: worker threads over the batch items, resume by content hash, summary files.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <ostream>
#include <set>
#include <sstream>
#include <thread>

#include "speaku2/audio/signal.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expressions.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/pipeline/auto_language.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/pipeline/recognised_script.hpp"
#include "speaku2/pipeline/batch.hpp"

namespace speaku2::pipeline {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

constexpr const char* kRecordDir = ".speaku2-batch";
constexpr const char* kOrderNote =
    "interleaved, shortest recording, longest, next shortest, next longest... (an early Ctrl-C "
    "leaves finished lines for --resume)";

double toDouble(const std::string& key, const std::string& value) {
  try {
    std::size_t used = 0;
    const double v = std::stod(value, &used);
    if (used == value.size()) return v;
  } catch (const std::exception&) {
  }
  throw InvalidArgument("setting " + key + "=" + value + " is not a number");
}

// Batch-wide options with an item's per-line settings applied.
SyncOptions itemOptions(const SyncOptions& base, const BatchItem& item) {
  SyncOptions o = base;
  for (const auto& [key, value] : item.settings) {
    if (key == "fps") {
      o.fps = toDouble(key, value);
    } else if (key == "dominance") {
      o.dominance = toDouble(key, value);
    } else if (key == "schema") {
      o.schema = value;
    } else if (key == "map") {
      o.mapPath = fs::path(value);
    } else if (key == "aligner") {
      o.aligner = value;
    } else if (key == "strategy") {
      o.strategy = value;
    } else if (key == "lead-ms") {
      o.leadMs = toDouble(key, value);
    } else if (key == "articulation") {
      o.articulation = toDouble(key, value);
    } else if (key == "blendshape") {
      o.blendshapeNode = value;
    } else if (key == "emotion") {
      const auto tag = core::parseEmotionTag(value);  // checked when the manifest was read
      o.emotion = tag ? tag->emotion : value;
      o.emotionIntensity = tag ? tag->intensity : std::nullopt;
    } else if (key == "lexicon") {
      o.g2p.lexiconPath = fs::path(value);
    } else if (key == "language") {
      o.g2p.language = value;
    } else if (key == "calibration") {
      o.calibrationPath = fs::path(value);
    } else if (key == "g2p") {
      if (value == "rules") {
        o.g2p.mode = core::G2pMode::Rules;
      } else if (value == "dict") {
        o.g2p.mode = core::G2pMode::Dict;
      } else if (value == "auto") {
        o.g2p.mode = core::G2pMode::Auto;
      } else {
        throw InvalidArgument("setting g2p=" + value + " must be rules, dict or auto");
      }
      // batch has no --g2p: the way out of g2p=dict is the line's own settings.
      o.g2p.unknownWordAdvice =
          "add it to a lexicon (lexicon=FILE on the line, or --lexicon) or set g2p=auto on the line "
          "for the letter rules";
    }
  }
  o.progress = false;  // the batch has its own progress
  return o;
}

// The hash of a file an option names ("" for a built-in name or a file that does not read: the
// Session reports that), so editing the file under the same name redoes the outputs on resume.
// Every line of a batch asks for it, so a file is read once while its size and time stay the
// same: a 50 MB rig is not hashed again for each of thousands of lines.
std::string optionFileHash(const fs::path& p) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return "";
  const auto size = fs::file_size(p, ec);
  const auto time = fs::last_write_time(p, ec);
  if (ec) return "";
  struct Known {
    std::uintmax_t size;
    fs::file_time_type time;
    std::string hash;
  };
  static std::mutex mutex;
  static std::map<std::string, Known> known;
  const std::string key = fs::absolute(p, ec).lexically_normal().string();
  {
    const std::lock_guard<std::mutex> lock(mutex);
    const auto it = known.find(key);
    if (it != known.end() && it->second.size == size && it->second.time == time) return it->second.hash;
  }
  std::ifstream in(p, std::ios::binary);
  std::ostringstream bytes;
  bytes << in.rdbuf();
  const std::string hash = std::to_string(fnv1a64(bytes.str()));
  const std::lock_guard<std::mutex> lock(mutex);
  known[key] = Known{size, time, hash};
  return hash;
}

// Everything in SyncOptions that changes outputs, as one string: a Session cache key and part
// of the resume hash.
std::string optionsKey(const SyncOptions& o) {
  char num[64];
  std::snprintf(num, sizeof num, "%.6g|%.6g|%.6g|%.6g", o.fps, o.dominance.value_or(-1.0), o.leadMs.value_or(-1.0),
                o.articulation);
  std::string k = std::string(num) + "|" + o.schema + "|" + (o.mapPath ? o.mapPath->string() : "") +
                  "|" + o.blendshapeNode + "|" + o.aligner + "|" + o.strategy + "|" +
                  std::to_string(int(o.g2p.mode)) + "|" + o.g2p.dictionaryPath.string() + "|" +
                  (o.g2p.lexiconPath ? o.g2p.lexiconPath->string() : "") + "|";
  for (const auto& f : o.formats) k += f + ",";
  // The expression layer, only when it differs from the default (so earlier records resume).
  if (!o.emotion.empty()) k += "|emotion=" + o.emotion + ":" + std::to_string(o.emotionIntensity.value_or(1.0));
  if (!o.blinks) k += "|blinks=off";
  if (!o.questionCue) k += "|question-cue=off";
  if (o.browsProsody) k += "|brows=prosody";
  if (o.expressionMapPath) k += "|expression-map=" + o.expressionMapPath->string() + ":" + optionFileHash(*o.expressionMapPath);
  if (!o.expressionBlendshape.empty()) k += "|expression-blendshape=" + o.expressionBlendshape;
  if (o.review) k += "review,";
  if (o.rigGlb) k += "|rig=" + o.rigGlb->string();
  if (o.g2p.language != "en") k += "|language=" + o.g2p.language;
  // The files that schema, map, lexicon and rig name, by content like the calibration below
  // (nothing added without such a file, so earlier records of those runs still resume).
  const std::string files = optionFileHash(o.schema) + "," + (o.mapPath ? optionFileHash(*o.mapPath) : "") +
                            "," + (o.g2p.lexiconPath ? optionFileHash(*o.g2p.lexiconPath) : "") + "," +
                            (o.rigGlb ? optionFileHash(*o.rigGlb) : "");
  if (files != ",,,") k += "|files=" + files;
  if (o.calibrationPath) {
    // Its content too: a calibration measured again under the same name redoes the files.
    std::string text;
    try {
      text = core::readTextFile(*o.calibrationPath);
    } catch (const Error&) {  // unreadable: the Session says so, naming the file
    }
    k += "|calibration=" + o.calibrationPath->string() + "\n" + text;
  }
  return k;
}

fs::path recordPath(const fs::path& outDir, const std::string& name) {
  return outDir / kRecordDir / (name + ".json");
}

class Reporter {
 public:
  Reporter(std::ostream* out, ProgressMode mode, BatchProgress start)
      : out_(mode == ProgressMode::None ? nullptr : out), mode_(mode), p_(start), t0_(Clock::now()) {
    if (!out_) return;
    if (mode_ == ProgressMode::Json) {
      *out_ << formatProgressJson("start", p_) << "\n" << std::flush;
    } else {
      if (p_.filesTotal > 1) *out_ << "batch: order: " << kOrderNote << "\n";
      *out_ << "\r" << formatProgressBar(p_) << "\x1b[K" << std::flush;
    }
  }
  void item(const BatchRecord& r, double probedSec) {
    std::lock_guard<std::mutex> lock(mu_);
    ++p_.filesDone;
    if (r.status != "ok") ++p_.filesFailed;
    p_.audioSecDone += probedSec;  // a resumed or failed file is done too, but not in the ETA
    if (r.resumed) p_.audioSecResumed += probedSec;
    if (r.status != "ok") p_.audioSecFailed += probedSec;
    p_.elapsedSec = std::chrono::duration<double>(Clock::now() - t0_).count();
    if (!out_) return;
    if (mode_ == ProgressMode::Json) {
      *out_ << formatProgressJson("file", p_, &r) << "\n" << std::flush;
    } else {
      if (r.status != "ok") *out_ << "\r\x1b[K" << r.name << ": failed: " << r.error << "\n";
      *out_ << "\r" << formatProgressBar(p_) << "\x1b[K" << std::flush;
    }
  }
  void done() {
    std::lock_guard<std::mutex> lock(mu_);
    p_.elapsedSec = std::chrono::duration<double>(Clock::now() - t0_).count();
    if (!out_) return;
    if (mode_ == ProgressMode::Json) {
      *out_ << formatProgressJson("done", p_) << "\n" << std::flush;
    } else {
      *out_ << "\r" << formatProgressBar(p_) << "\x1b[K\n" << std::flush;
    }
  }

 private:
  std::ostream* out_;
  ProgressMode mode_;
  BatchProgress p_;
  Clock::time_point t0_;
  std::mutex mu_;
};

struct Worker {
  std::map<std::string, std::unique_ptr<Session>> sessions;  // one per distinct settings
};

/// Size and hash of an output just written (`path`), named `file` in the record.
BatchRecord::OutputCheck outputCheck(const fs::path& path, const std::string& file) {
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_regular_file(path, ec)) return {file, 0, ""};  // a device
  const std::string bytes = core::readBinaryFile(path);
  return {file, bytes.size(), std::to_string(fnv1a64(bytes))};
}

/// Why a finished line's outputs are no longer what it wrote ("" when all are intact): a file
/// missing, of another size or content than the record says, or a record without sizes and
/// hashes (an earlier version's).
std::string damagedOutput(const BatchRecord& prev, const fs::path& outDir) {
  if (prev.outputChecks.size() != prev.outputs.size()) return "its record has no sizes and hashes of the outputs";
  for (const auto& c : prev.outputChecks) {
    const fs::path path = outDir / c.file;
    std::error_code ec;
    if (!fs::exists(path, ec)) return c.file + " is missing";
    if (c.hash.empty()) continue;  // a device or pipe: nothing to compare
    const auto size = fs::file_size(path, ec);
    if (ec || size != c.bytes) {
      return c.file + " has " + std::to_string(ec ? 0 : size) + " bytes, " + std::to_string(c.bytes) + " were written";
    }
    try {
      if (std::to_string(fnv1a64(core::readBinaryFile(path))) != c.hash) return c.file + " has changed since it was written";
    } catch (const Error&) {
      return c.file + " cannot be read";
    }
  }
  return "";
}

BatchRecord processItem(const BatchItem& item, const BatchOptions& options, Worker& worker,
                        double probedSec) {
  BatchRecord r;
  r.name = item.name;
  r.audio = item.audioPath.string();
  r.audioSec = probedSec;
  const auto t0 = Clock::now();
  const fs::path record = recordPath(options.outDir, item.name);
  try {
    if (!item.error.empty()) throw InputError(item.error);
    // Messages name the line's own settings as the line sets them (calibration=, "this line").
    SettingWords words;
    words.command = "batch";
    for (const auto& setting : item.settings) words.lineSettings.insert(setting.first);
    // A manifest line's own settings fail with that line named, like its other mistakes.
    const auto withOrigin = [&](const Error& e) {
      std::string message = e.what();
      if (const auto* refused = dynamic_cast<const SettingRefused*>(&e)) message = settingMessage(refused->problem(), words);
      return InputError(item.settings.empty() ? message : item.origin + ": " + message);
    };
    SyncOptions opts;
    try {
      opts = itemOptions(options.sync, item);
    } catch (const Error& e) {
      throw withOrigin(e);
    }
    // --language auto (or a line's language=auto): the language this line's script fits best.
    std::string autoNote;
    if (core::asciiLower(opts.g2p.language) == "auto") {
      if (item.recognise) {
        opts.g2p.language = "en";  // without a script the speech is recognised in English
      } else {
        try {
          autoNote = resolveAutoLanguage(opts.g2p, item.inlineScript ? *item.inlineScript
                                                                     : core::readScriptFile(*item.scriptPath));
        } catch (const Error& e) {
          throw withOrigin(e);
        }
      }
    }
    const std::string key = optionsKey(opts);
    r.inputHash = inputHash(item, key);
    std::error_code ec;
    std::string redone;  // why --resume does a finished line again
    if (options.resume && fs::exists(record, ec)) {
      if (auto prev = parseRecordJson(core::readTextFile(record))) {
        if (prev->status == "ok" && prev->inputHash == r.inputHash) {
          redone = damagedOutput(*prev, options.outDir);
          if (redone.empty()) {
            prev->resumed = true;
            prev->audio = r.audio;  // the same bytes, maybe moved: the summary names this run's file
            return *prev;
          }
        }
      }
    }
    auto& session = worker.sessions[key];
    if (!session) {
      try {
        session = std::make_unique<Session>(opts);
      } catch (const Error& e) {
        throw withOrigin(e);
      }
    }
    SyncRequest req;
    req.audioPath = item.audioPath;
    const fs::path rel(item.name);
    fs::path transcript;  // NAME.transcript.txt of a recording without a script
    if (item.recognise) {
      // As sync without --script: only a language with a recogniser (language.tsv recogniser)
      // is recognised; another language's speech would come back as words of the model's.
      if (const auto& lang = core::language(opts.g2p.language); lang.recogniser.empty()) {
        throw InputError(item.origin + ": no script, and without one the speech is recognised in " +
                         core::recognisedLanguageNames() + " only, but the language is " + lang.code + " (" +
                         lang.name + "); give the line a script");
      }
      transcript = transcriptPath(options.outDir / rel.parent_path(), rel.filename().string());
      req.scriptText = recogniseScript(item.audioPath, opts.g2p.language);
      req.scriptName = transcript.filename().string() + " (recognised)";
    } else if (item.inlineScript) {
      req.scriptText = *item.inlineScript;
      req.scriptName = item.origin;
      req.scriptNamesLine = true;
    } else {
      req.scriptText = core::readScriptFile(*item.scriptPath);
      req.scriptName = item.scriptPath->string();
    }
    req.outDir = options.outDir / rel.parent_path();
    req.outputName = rel.filename().string();
    // The session creates OUTDIR/scene1 when it writes, so a line that fails leaves no empty one.
    SyncResult res;
    try {
      res = session->run(req);
    } catch (const ScriptWordError& e) {
      throw InputError(e.message(words.command));
    } catch (const SettingRefused& e) {
      e.rethrowIn(words);
    }
    r.status = "ok";
    r.audioSec = res.audioSec;
    r.aligner = res.alignerUsed;
    r.language = res.chart.language;
    r.meanConfidence = res.meanConfidence;
    r.flaggedWords = res.flaggedWords;
    r.words = int(res.chart.words.size());
    r.notes = res.diagnostics;
    if (res.reviewAdviceNote) {  // batch --review, not sync's
      std::string& note = r.notes[*res.reviewAdviceNote];
      note = note.substr(0, note.size() - reviewAdvice("sync").size()) + reviewAdvice(words.command);
    }
    if (!redone.empty()) r.notes.insert(r.notes.begin(), "resume: done again: " + redone);
    if (!autoNote.empty()) r.notes.insert(r.notes.begin(), autoNote);
    if (!transcript.empty()) {
      fs::create_directories(transcript.parent_path());
      core::writeFileAtomically(transcript, req.scriptText + "\n");
      res.written.insert(res.written.begin(), transcript);
      r.notes.insert(r.notes.begin(), "no script: aligned the recognised words, written to " +
                                          transcript.lexically_relative(options.outDir).generic_string() +
                                          "; correct it and give it as the script");
    }
    for (const auto& w : res.written) {
      r.outputs.push_back(w.lexically_relative(options.outDir).generic_string());
      r.outputChecks.push_back(outputCheck(w, r.outputs.back()));
    }
    r.processingSec = std::chrono::duration<double>(Clock::now() - t0).count();
    fs::create_directories(record.parent_path(), ec);
    core::writeFileAtomically(record, formatRecordJson(r));
    return r;
  } catch (const std::exception& e) {
    // One bad file never stops the batch: any error (speaku2::Error or not) fails this item.
    r.status = "failed";
    r.error = e.what();
    r.processingSec = std::chrono::duration<double>(Clock::now() - t0).count();
    // Its outputs are no longer the result of these inputs. Not for an item that failed before
    // running (item.error): its name may be another item's (two audio files "a.wav", "a.flac"),
    // whose record is not this item's to delete, and it wrote nothing.
    std::error_code ec;
    if (item.error.empty()) fs::remove(record, ec);
    return r;
  }
}

/// The summary an earlier batch left in `outDir` (STEM.json, else STEM.tsv), if any. Throws
/// InputError when it exists but does not read, naming it and what to do.
std::optional<BatchSummary> readEarlierSummary(const fs::path& outDir, const std::string& stem) {
  for (const char* ext : {".json", ".tsv"}) {
    const fs::path path = outDir / (stem + ext);
    std::error_code ec;
    if (!fs::exists(path, ec)) continue;
    try {
      return parseSummary(core::readTextFile(path), path.string());
    } catch (const Error& e) {
      throw InputError(std::string(e.what()) + "; batch adds its lines to the summary of the folder's earlier runs: " +
                       "move " + path.string() + " away (or choose another -o) and run again");
    }
  }
  return std::nullopt;
}

}  // namespace

BatchSummary runBatch(const BatchInputs& inputs, const BatchOptions& options, std::ostream* progressOut) {
  // -o a file, or under one, or in a folder that cannot be written: said as sync says it.
  checkOutputDir(options.outDir, "batch");
  std::error_code ec;
  fs::create_directories(options.outDir, ec);
  if (!fs::is_directory(options.outDir, ec)) {
    throw InputError("batch: cannot create output folder " + options.outDir.string() +
                     "; check the path and its permissions");
  }
  if (options.jobs < 1) {
    throw InvalidArgument("batch: --jobs must be at least 1, got " + std::to_string(options.jobs));
  }
  // Read before any work: a summary that does not read is refused now, not after hours of it.
  const std::string stem = summaryStem(options.shard);
  const std::optional<BatchSummary> earlier = readEarlierSummary(options.outDir, stem);
  std::vector<const BatchItem*> todo;
  for (const auto& item : inputs.items) {
    if (inShard(item, options.shard)) todo.push_back(&item);
  }
  // Durations from the headers (cheap) for the bar and ETA; a header that does not read is
  // left to the worker, which reports it as that item's error.
  std::vector<double> probed(todo.size(), 0.0);
  BatchProgress start;
  start.filesTotal = int(todo.size());
  for (std::size_t i = 0; i < todo.size(); ++i) {
    if (!todo[i]->error.empty() || todo[i]->audioPath.empty()) continue;
    try {
      probed[i] = audio::probeAudio(todo[i]->audioPath).durationSec();
    } catch (const Error&) {
    }
    start.audioSecTotal += probed[i];
  }
  start.order = "interleaved";
  ProgressMode mode = options.progress == ProgressMode::Auto ? ProgressMode::Json : options.progress;
  Reporter reporter(progressOut, mode, start);

  // Interleaved: the shortest recording, the longest, the next shortest, the next longest...
  // Longest first (LPT scheduling) kept workers finishing together but had nothing finished
  // for minutes, so a Ctrl-C early left nothing to resume from; shortest first finishes lines
  // early but leaves the longest for last, one worker on it while the others wait. Interleaving
  // finishes a line within the first short recording and spreads the long ones through the run.
  std::vector<std::size_t> byLength(todo.size());
  for (std::size_t i = 0; i < byLength.size(); ++i) byLength[i] = i;
  std::stable_sort(byLength.begin(), byLength.end(),
                   [&](std::size_t a, std::size_t b) { return probed[a] < probed[b]; });
  std::vector<std::size_t> order;
  order.reserve(todo.size());
  for (std::size_t lo = 0, hi = byLength.size(); lo < hi;) {
    order.push_back(byLength[lo++]);
    if (lo < hi) order.push_back(byLength[--hi]);
  }
  std::vector<BatchRecord> records(todo.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    Worker worker;
    for (std::size_t k = next++; k < order.size(); k = next++) {
      const std::size_t i = order[k];
      records[i] = processItem(*todo[i], options, worker, probed[i]);
      reporter.item(records[i], probed[i]);
    }
  };
  const int threads = std::max(1, std::min<int>(options.jobs, int(todo.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  reporter.done();

  BatchSummary summary;
  summary.shard = std::to_string(options.shard.index) + "/" + std::to_string(options.shard.count);
  summary.records = std::move(records);
  // The folder's earlier summary keeps its lines for recordings this run did not touch (another
  // manifest into the same folder); this run's lines replace theirs. TSV and JSON are one set.
  BatchSummary written = summary;
  if (earlier) {
    std::set<std::string> names;
    for (const auto& r : summary.records) names.insert(r.name);
    for (const auto& r : earlier->records) {
      if (!names.count(r.name)) written.records.push_back(r);
    }
    std::stable_sort(written.records.begin(), written.records.end(),
                     [](const BatchRecord& a, const BatchRecord& b) { return a.name < b.name; });
  }
  core::writeFilesAtomically({{options.outDir / (stem + ".tsv"), formatSummaryTsv(written)},
                              {options.outDir / (stem + ".json"), formatSummaryJson(written)}});
  return summary;
}

}  // namespace speaku2::pipeline

namespace speaku2::pipeline {

std::string oversubscriptionNote(int jobs, int threads, unsigned cores) {
  if (threads <= 1 || cores == 0 || std::int64_t(jobs) * threads <= std::int64_t(cores)) return {};
  return "batch: note: --jobs " + std::to_string(jobs) + " x --threads " + std::to_string(threads) + " = " +
         std::to_string(std::int64_t(jobs) * threads) + " threads on " + std::to_string(cores) +
         " cores: they take turns, and each worker loads decoders for each of its threads; for "
         "many recordings --jobs " + std::to_string(cores) + " --threads 1 is faster (docs/batch.md, Parallel workers)";
}

}  // namespace speaku2::pipeline
