// pipeline::Session: phonemizer, aligner and keyframe strategy loaded once, run per recording.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <set>

#include "progress.hpp"
#include "speaku2/align/factory.hpp"
#include "speaku2/align/readings.hpp"
#include "speaku2/audio/features.hpp"
#include "speaku2/audio/signal.hpp"
#include "speaku2/core/calibration.hpp"
#include "speaku2/core/chart_pronunciation.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/expression_layer.hpp"
#include "speaku2/core/keyframe.hpp"
#include "speaku2/core/language.hpp"
#include "speaku2/core/keys_output.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/scratch.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/viseme_schema.hpp"
#include "speaku2/formats/format.hpp"
#include "speaku2/formats/gltf.hpp"
#include "speaku2/pipeline/review.hpp"
#include "speaku2/pipeline/setting_error.hpp"
#include "speaku2/pipeline/sync.hpp"
#include "speaku2/pipeline/timing_flags.hpp"
#include "speaku2/pipeline/timing_history.hpp"

namespace speaku2::pipeline {
namespace {

using detail::FileProgress;

/// The bar of the Session::run() in progress on this thread: align() draws into it instead of
/// starting a bar of its own, so sync shows one bar from reading to writing.
thread_local FileProgress* tRunProgress = nullptr;

struct RunProgressScope {
  explicit RunProgressScope(FileProgress* p) : previous(tRunProgress) { tRunProgress = p; }
  ~RunProgressScope() { tRunProgress = previous; }
  RunProgressScope(const RunProgressScope&) = delete;
  RunProgressScope& operator=(const RunProgressScope&) = delete;
  FileProgress* previous;
};

/// Flagged words a note names before "..." when a review report lists them all.
constexpr std::size_t kDoubtfulWordsListed = 3;

/// Seconds with two decimals, for notes.
std::string secondsText(double s) { return core::fixedDecimals(s, 2); }

/// Tells where to listen: the words the aligner marked (AlignOutcome::mayNotMatch: the
/// recording may not say them, or has speech the script lacks beside them), the flagged words
/// (TimedWord::flagged: the calibrated timing flag, timing_flags.hpp: their start or end may be
/// more than 50 ms off), and a warning when at least half the words are marked or below
/// kReviewLowConfidence, which with the right script only the hoarse, quiet dev speaker comes
/// near (41-45%). `advice` follows "listen there" (the first of the notes); `listed` words are
/// named (the review report has the rest).
void noteDoubtfulWords(const AlignOutcome& out, std::vector<std::string>& notes, const std::string& advice,
                       std::size_t listed) {
  constexpr std::size_t kMinWords = 5;
  const core::TimingChart& chart = out.chart;
  std::size_t aligned = 0, marked = 0, flagged = 0, doubtful = 0;
  std::string markedWhere, flaggedWhere;
  const auto name = [&](std::string& where, std::size_t count, const core::TimedWord& w) {
    if (count < listed) where += (count ? ", '" : "'") + w.text + "' at " + secondsText(w.startSec) + " s";
  };
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    const auto& w = chart.words[i];
    if (w.source == core::TimingSource::Locked) continue;
    ++aligned;
    const bool mark = i < out.mayNotMatch.size() && out.mayNotMatch[i];
    if (mark || w.confidence < kReviewLowConfidence) ++doubtful;
    if (mark) name(markedWhere, marked++, w);
    if (w.flagged) name(flaggedWhere, flagged++, w);
  }
  if (marked > 0) {
    notes.push_back(std::to_string(marked) + " of " + std::to_string(aligned) + " words may not match the recording (" +
                    markedWhere + (marked > listed ? ", ..." : "") + "): listen there" + advice);
  }
  if (flagged > 0) {
    // docs/accuracy.md, Flags: about 4 in 10 flagged words of the real-speech dev sets are off.
    notes.push_back(std::to_string(flagged) + " of " + std::to_string(aligned) +
                    " words may be placed more than 50 ms off (" + flaggedWhere + (flagged > listed ? ", ..." : "") +
                    "): check their edges" + (marked > 0 ? std::string() : advice));
  }
  // Words of another language scored by the English model (Italian through its phone mapping)
  // fit it less well than English words: a low score there says little about the script.
  const auto& lang = core::language(chart.language.empty() ? "en" : chart.language);
  if (lang.acousticModel != lang.code) {
    if (marked > 0) {
      notes.push_back(lang.name + " words are scored by the English acoustic model, so more of them are "
                      "flagged than in an English line: take the flags as a rough guide");
    }
    return;
  }
  if (aligned >= kMinWords && 2 * doubtful >= aligned) {
    notes.push_back("the script may not be this recording's: " + std::to_string(doubtful) + " of " +
                    std::to_string(aligned) + " words fit the speech poorly (confidence below " +
                    secondsText(kReviewLowConfidence) + " or flagged); check that it is");
  }
}

}  // namespace

std::string outputNameProblem(const std::string& name) {
  const std::filesystem::path p(name);
  bool escapes = p.is_absolute() || p.has_root_path();
  for (const auto& part : p) escapes = escapes || part == "..";  // "take..2" is a plain name
  if (escapes) return "output name '" + name + "' must stay inside OUTDIR (no '..', not absolute)";
  // "." wrote OUTDIR/..words.tsv, "a/" the hidden a/.mel: the last part must be a file name.
  const std::string last = p.filename().string();
  if (!name.empty() && (last.empty() || last == "." || name.back() == '/')) {
    return "output name '" + name + "' must end in a file name (such as take1 or scene1/take1)";
  }
  return "";
}

void checkOutputName(const std::string& name) {
  if (const std::string problem = outputNameProblem(name); !problem.empty()) {
    throw InvalidArgument("sync: --name: " + problem + "; give a plain name such as take1");
  }
}

void checkOutputDir(const std::filesystem::path& outDir, const std::string& command) {
  namespace fs = std::filesystem;
  std::error_code ec;
  // The folder itself, or the nearest parent that exists: the missing ones are created there.
  fs::path existing = outDir;
  while (!existing.empty() && !fs::exists(existing, ec)) existing = existing.parent_path();
  if (existing.empty()) existing = ".";
  const bool isOutDir = existing == outDir;
  if (!fs::is_directory(existing, ec)) {
    throw InputError(isOutDir ? command + ": output path " + outDir.string() + " is not a folder; give a folder with -o"
                              : command + ": cannot create output folder " + outDir.string() + ": " +
                                    existing.string() + " is a file, not a folder; choose another path with -o");
  }
  const fs::path probe = core::temporaryName(existing, "probe");
  {
    std::ofstream out(probe);
    if (!out) {
      throw InputError(isOutDir ? command + ": cannot write in output folder " + outDir.string() +
                                      "; check its permissions or choose another with -o"
                                : command + ": cannot create output folder " + outDir.string() +
                                      ": cannot write in " + existing.string() +
                                      "; check its permissions or choose another with -o");
    }
  }
  fs::remove(probe, ec);
}

/// Each chart word's pitch peak (semitones over the take's median pitch in its words) and level
/// (dB over the median word's), for the brow raises of --brows prosody. A word's peak is the
/// 90th percentile of its voiced frames' pitch, so one octave error does not make it prominent.
static std::vector<core::WordProsody> wordProsody(const audio::Signal& signal, const core::TimingChart& chart) {
  const audio::Features f = audio::analyze(signal);
  std::vector<audio::TimeSpan> spans;
  for (const auto& w : chart.words) spans.push_back({w.startSec, w.endSec});
  std::vector<double> levels = audio::spanLevelsDb(signal, spans);
  std::vector<std::vector<double>> pitches(chart.words.size());
  std::vector<double> all;
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    if (f.size() == 0) break;
    for (std::size_t t = f.frameAt(chart.words[i].startSec); t < f.size() && f.timeSec(t) <= chart.words[i].endSec; ++t) {
      if (f.pitchHz[t] > 0.0f) pitches[i].push_back(12.0 * std::log2(double(f.pitchHz[t])));
    }
    all.insert(all.end(), pitches[i].begin(), pitches[i].end());
  }
  auto quantile = [](std::vector<double> v, double q) {
    const auto k = static_cast<std::ptrdiff_t>(q * double(v.size() - 1));
    std::nth_element(v.begin(), v.begin() + k, v.end());
    return v[static_cast<std::size_t>(k)];
  };
  const double medianPitch = all.empty() ? 0.0 : quantile(all, 0.5);
  const double medianLevel = levels.empty() ? 0.0 : quantile(levels, 0.5);
  std::vector<core::WordProsody> out(chart.words.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!pitches[i].empty()) out[i].pitchSt = quantile(pitches[i], 0.9) - medianPitch;
    out[i].levelDb = levels[i] - medianLevel;
  }
  return out;
}

/// Each chart phone's level against the median level of the recording's vowels, dB, from their
/// levels (spanLevelsDb, from timingEvidence's pass).
static std::vector<double> relativePhoneLevels(std::vector<double> levels, const core::TimingChart& chart) {
  std::vector<double> vowels;
  for (std::size_t i = 0; i < chart.phones.size(); ++i) {
    const auto ph = core::phonemeFromArpabet(chart.phones[i].phone);
    if (ph && core::isVowel(*ph)) vowels.push_back(levels[i]);
  }
  if (vowels.empty()) return {};
  std::nth_element(vowels.begin(), vowels.begin() + std::ptrdiff_t(vowels.size() / 2), vowels.end());
  const double median = vowels[vowels.size() / 2];
  for (double& l : levels) l -= median;
  return levels;
}

namespace {

std::vector<std::string> emotionNames() {
  std::vector<std::string> names;
  for (const auto& e : core::builtinEmotions()) names.push_back(e.name);
  return names;
}

/// The script's emotion markup ({happy} ... {neutral}) on the chart's words that have no emotion
/// of their own (a corrections file's word keeps the file's), and where its questions end.
void applyScriptMarkup(const std::vector<core::ScriptWord>& words, const std::optional<CorrectionPlan>& plan,
                       AlignOutcome& out) {
  if (out.chart.words.size() != words.size()) return;
  for (std::size_t i = 0; i < words.size(); ++i) {
    out.questionEnds.push_back(words[i].questionEnd);
    const bool fromFile = plan && i < plan->fileWord.size() && plan->fileWord[i].has_value();
    core::TimedWord& w = out.chart.words[i];
    if (fromFile || !w.emotion.empty() || w.emotionIntensity) continue;
    w.emotion = words[i].emotion;
    w.emotionIntensity = words[i].emotionIntensity;
  }
}

}  // namespace

struct Session::Impl {
  SyncOptions options;
  core::Phonemizer phonemizer;
  std::unique_ptr<align::Aligner> aligner;
  std::unique_ptr<core::KeyframeStrategy> strategy;
  core::VisemeSchema schema;
  core::TargetMap targets;
  core::ExpressionMap expressionMap;
  std::optional<core::Calibration> calibration;
  std::vector<std::string> writtenFormats;  ///< what run() writes: options.formats it can
  std::vector<const formats::Format*> skippedFormats;  ///< options.formats it cannot at options.fps
  std::string skippedWhy;                              ///< why not, for every run's note

  explicit Impl(SyncOptions o) : options(std::move(o)), phonemizer(options.g2p) {
    if (!(options.fps >= core::kMinFps && options.fps <= core::kMaxFps)) {
      throw InvalidArgument("sync: --fps must be in [" + core::fixedDecimals(core::kMinFps, 0) + ", " +
                            core::fixedDecimals(core::kMaxFps, 0) + "] frames per second, got " +
                            (std::abs(options.fps) < 1e9 ? core::fixedDecimals(options.fps, 3) : "out of range"));
    }
    if (options.dominance && !(*options.dominance >= 0.0 && *options.dominance <= 1.0)) {
      throw InvalidArgument("sync: --dominance must be in [0, 1], got " + std::to_string(*options.dominance));
    }
    if (!core::isValidMayaNodeName(options.blendshapeNode)) {  // before any audio is read
      throw InvalidArgument("sync: --blendshape " + core::invalidMayaNodeNameMessage(options.blendshapeNode));
    }
    if (options.threads < 1) {
      throw InvalidArgument("sync: --threads must be at least 1, got " + std::to_string(options.threads));
    }
    align::AlignerConfig alignerConfig;
    alignerConfig.threads = options.threads;
    alignerConfig.language = core::language(options.g2p.language).code;
    aligner = align::makeAligner(options.aligner, alignerConfig);
    if (options.calibrationPath) {
      calibration = core::loadCalibration(options.calibrationPath->string());
      SettingProblem problem;
      problem.value = options.calibrationPath->string();
      problem.measured = calibration->aligner;
      problem.names = align::alignerNames();
      if (std::find(problem.names.begin(), problem.names.end(), calibration->aligner) == problem.names.end()) {
        problem.kind = SettingProblem::Kind::CalibrationUnknownAligner;
        throw SettingError<InputError>(std::move(problem));
      }
      if (calibration->aligner != aligner->name()) {
        problem.kind = SettingProblem::Kind::CalibrationOtherAligner;
        problem.used = aligner->name();
        problem.aligner = options.aligner;
        problem.names.clear();
        throw SettingError<InvalidArgument>(std::move(problem));
      }
    }
    strategy = core::makeKeyframeStrategy(options.strategy);
    schema = core::loadSchema(options.schema);
    targets = options.mapPath ? core::loadTargetMap(*options.mapPath, schema) : core::defaultTargetMap(schema);
    expressionMap = options.expressionMapPath ? core::loadExpressionMap(*options.expressionMapPath)
                                              : core::defaultExpressionMap();
    if (!options.emotion.empty() && !core::findEmotion(options.emotion)) {
      SettingProblem problem;
      problem.kind = SettingProblem::Kind::UnknownEmotion;
      problem.value = options.emotion;
      problem.names = emotionNames();
      throw SettingError<InvalidArgument>(std::move(problem));
    }
    if (!options.expressionBlendshape.empty() && !core::isValidMayaNodeName(options.expressionBlendshape)) {
      throw InvalidArgument("sync: --expression-blendshape " +
                            core::invalidMayaNodeNameMessage(options.expressionBlendshape, "--expression-blendshape"));
    }
    (void)formats::selectFormats(options.formats);  // a bad --format fails before any audio is read
    chooseFormats();
    std::error_code rigError;
    if (options.rigGlb && !std::filesystem::is_regular_file(*options.rigGlb, rigError)) {
      throw InputError("sync: --rig " + options.rigGlb->string() +
                       " is not a file; give a .glb exported with shape keys (docs/rigs.md)");
    }
    // --rig only changes what the glb format writes: the default set gets the glb (the rig is
    // what the user asked for); a --format list without it would ignore the rig.
    if (options.rigGlb &&
        std::find(writtenFormats.begin(), writtenFormats.end(), "glb") == writtenFormats.end()) {
      if (options.formatsListed) {
        throw InvalidArgument("sync: --rig " + options.rigGlb->string() +
                              " is animated in the glb format, which this run does not write; add "
                              "glb to --format (e.g. --format glb,json) or leave out --rig");
      }
      writtenFormats.push_back("glb");
    }
    // A rig without the map's targets fails now, not after the recording is aligned.
    if (options.rigGlb) formats::checkRigGlb(*options.rigGlb, targets.targets, "sync: --rig " + options.rigGlb->string());
  }

  // The Maya formats at a rate Maya has no time unit for: an error when the user listed them,
  // left out of the default set (and of "all") with a note, so a 27 fps run still gets the rest.
  void chooseFormats() {
    for (const formats::Format* f : formats::selectFormats(options.formats)) {
      const std::string why = formats::formatProblemAtFps(*f, options.fps);
      if (why.empty()) {
        writtenFormats.push_back(f->name);
        continue;
      }
      if (options.formatsListed) {
        SettingProblem problem;
        problem.kind = SettingProblem::Kind::FormatAtFps;
        problem.value = f->name;
        problem.why = why;
        throw SettingError<InvalidArgument>(std::move(problem));
      }
      skippedFormats.push_back(f);
      skippedWhy = why;
    }
    if (writtenFormats.empty()) throw InvalidArgument("sync: --format: " + skippedWhy);
  }
};

Session::Session(SyncOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Session::~Session() = default;
const SyncOptions& Session::options() const { return impl_->options; }
std::string Session::alignerName() const { return impl_->aligner->name(); }

const core::VisemeSchema& Session::schema() const { return impl_->schema; }

AlignOutcome Session::align(const std::filesystem::path& audioPath, const std::string& scriptText,
                            const std::string& scriptName,
                            const std::optional<std::filesystem::path>& correctionsPath,
                            const std::filesystem::path& historyPath) const {
  AlignOutcome out = alignWords(audioPath, scriptText, scriptName, correctionsPath, historyPath);
  // No review report here (align, eval): name every flagged word.
  noteDoubtfulWords(out, out.diagnostics, ", and check the script against what is said", out.chart.words.size());
  return out;
}

namespace {

bool hasOtherReadings(const align::AlignInput& input) {
  return std::any_of(input.words.begin(), input.words.end(),
                     [](const core::ScriptWord& w) { return !w.otherReadings.empty(); });
}

/// Only the acoustic aligner hears which reading is said; the energy aligner keeps the first.
bool hearsReadings(const align::Aligner& aligner) { return aligner.name().rfind("acoustic", 0) == 0; }

/// Words of the script with other spoken readings (ScriptWord::otherReadings): the reading the
/// recording says (align::chooseReadings on the first alignment), and when one differs from
/// the first, `input` (words and pronunciations) and out.chart for what was said, a note per
/// changed token, and `note` the aligner's for the new alignment. Returns whether the chart
/// now follows another reading than the first.
bool alignSpokenReadings(const align::Aligner& aligner, const core::Phonemizer& phonemizer,
                         const audio::Signal& signal, align::AlignInput& input, AlignOutcome& out, std::string& note,
                         const std::function<std::string(const core::ScriptWord&)>& lineOf) {
  if (!hearsReadings(aligner) || !hasOtherReadings(input)) return false;
  const auto pronounce = [&](const std::string& w) { return phonemizer.pronounce(w); };
  const auto choices = align::chooseReadings(signal, input.words, out.chart, pronounce);
  std::vector<std::pair<std::size_t, std::size_t>> changed;
  for (const auto& c : choices) {
    if (c.reading > 0) changed.emplace_back(c.wordIndex, c.reading);
  }
  if (changed.empty()) return false;
  align::AlignInput spoken = input;
  spoken.judgeFit = true;
  spoken.words = core::withReadings(input.words, changed);
  spoken.pronunciations.clear();
  for (const auto& w : spoken.words) spoken.pronunciations.push_back(phonemizer.pronounce(w.text));
  core::TimingChart chart;
  try {
    chart = aligner.align(spoken);
  } catch (const InputError&) {
    return false;  // the one heard does not align: keep the first
  }
  for (const auto& [i, r] : changed) {
    const auto& head = input.words[i];
    std::vector<std::string> first;
    for (std::size_t k = i; k < i + head.readingLength; ++k) first.push_back(input.words[k].text);
    out.diagnostics.push_back("'" + head.typed + "' (" + lineOf(head) + ") heard as \"" +
                              core::joined(head.otherReadings[r - 1], " ") + "\", not \"" + core::joined(first, " ") +
                              "\": the chart and the keys follow what was said");
  }
  out.chart = std::move(chart);
  note = aligner.lastNote();
  input = std::move(spoken);
  return true;
}

/// The first alignment, then the readings said. A take said in another reading than the
/// script's first ("two fifty" for $2.50, "Rocky two" for Rocky II) may not fit the first
/// reading's words: when the aligner rejects them, the words are placed without that judgement
/// to hear which readings were said, and the take is rejected only when the readings heard do
/// not fit either.
void alignWithReadings(const align::Aligner& aligner, const core::Phonemizer& phonemizer,
                       const audio::Signal& signal, align::AlignInput& input, AlignOutcome& out, std::string& note,
                       const std::function<std::string(const core::ScriptWord&)>& lineOf) {
  try {
    out.chart = aligner.align(input);
  } catch (const InputError&) {
    if (!hearsReadings(aligner) || !hasOtherReadings(input)) throw;
    const std::exception_ptr rejected = std::current_exception();
    align::AlignInput placed = input;
    placed.judgeFit = false;
    try {
      out.chart = aligner.align(placed);
    } catch (const InputError&) {
      std::rethrow_exception(rejected);
    }
    if (!alignSpokenReadings(aligner, phonemizer, signal, placed, out, note, lineOf)) std::rethrow_exception(rejected);
    input = std::move(placed);
    return;
  }
  note = aligner.lastNote();
  alignSpokenReadings(aligner, phonemizer, signal, input, out, note, lineOf);
}

/// With a corrections file: the readings its words say (core::readingsIn), so that a chart
/// written from a take whose readings were chosen lines up with the script again; `input`'s
/// words and pronunciations changed to them, a note per changed token.
void readingsOfCorrections(const core::Phonemizer& phonemizer, const std::filesystem::path& correctionsPath,
                           double fps, align::AlignInput& input, AlignOutcome& out,
                           const std::function<std::string(const core::ScriptWord&)>& lineOf) {
  if (std::none_of(input.words.begin(), input.words.end(),
                   [](const core::ScriptWord& w) { return !w.otherReadings.empty(); })) {
    return;
  }
  std::vector<std::string> spoken;
  for (const auto& w : readCorrections(correctionsPath, fps).words) spoken.push_back(w.text);
  std::vector<std::pair<std::size_t, std::size_t>> changed;
  for (const auto& c : core::readingsIn(input.words, spoken)) {
    if (c.second > 0) changed.push_back(c);
  }
  if (changed.empty()) return;
  for (const auto& [i, r] : changed) {
    out.diagnostics.push_back("'" + input.words[i].typed + "' (" + lineOf(input.words[i]) + ") read as \"" +
                              core::joined(input.words[i].otherReadings[r - 1], " ") +
                              "\", as the corrections file has it");
  }
  input.words = core::withReadings(input.words, changed);
  input.pronunciations.clear();
  for (const auto& w : input.words) input.pronunciations.push_back(phonemizer.pronounce(w.text));
}

}  // namespace

AlignOutcome Session::alignWords(const std::filesystem::path& audioPath, const std::string& scriptText,
                                 const std::string& scriptName,
                                 const std::optional<std::filesystem::path>& correctionsPath,
                                 const std::filesystem::path& historyPath, bool scriptNamesLine) const {
  FileProgress ownBar(impl_->options.progress && !tRunProgress, audioPath.filename().string());
  FileProgress& progress = tRunProgress ? *tRunProgress : ownBar;
  const double span = tRunProgress ? 0.85 : 1.0;  // run() keeps the rest for keys and files
  progress.update(0.0, "reading audio");
  const audio::Signal signal = audio::loadAudio(audioPath, audio::kAnalysisRateHz, [&](double f) {
    progress.update(span * 0.3 * f, "reading audio");
  });
  progress.update(span * 0.3, "reading script");
  std::vector<std::string> directions;
  auto words = core::tokenizeScript(scriptText, scriptName, &directions, impl_->options.g2p.language);
  if (words.empty()) {
    throw InputError("sync: " + scriptName + ": the script has no words" +
                     (directions.empty() ? "" : " (only stage directions in [brackets], which are not spoken)") +
                     "; type the dialogue's words");
  }
  AlignOutcome out;
  if (!directions.empty()) {
    std::vector<std::string> shown(directions.begin(), directions.begin() + std::min<std::size_t>(directions.size(), 3));
    out.diagnostics.push_back(scriptName + ": " + std::to_string(directions.size()) + " stage direction" +
                              (directions.size() == 1 ? "" : "s") + " in [brackets] left out, not spoken (" +
                              core::joined(shown, ", ") + (directions.size() > 3 ? ", ..." : "") +
                              "); the mouth rests there. Type the words without brackets if they are said");
  }
  // Nothing to say in it (an emoji, "!!!"): left out, as keys keys nothing for such a chart word.
  for (const auto& t : core::unsaidTokens(scriptText, scriptName, impl_->options.g2p.language)) {
    out.diagnostics.push_back((scriptNamesLine ? scriptName : scriptName + " line " + std::to_string(t.line)) +
                              ": '" + t.typed + "' has no letters or digits to say; left out of the alignment");
  }
  out.audioSec = signal.durationSec();
  if (signal.source.sampleRateHz > 0 && signal.source.sampleRateHz < audio::kAnalysisRateHz) {
    // Measured on lj_ resampled to 8 kHz: acoustic 33.4 ms / 84.1% within 50 ms against
    // 23.2 ms / 92.8%, energy 46.6 ms against 35.7 ms (docs/accuracy.md).
    out.diagnostics.push_back(audioPath.filename().string() + " is sampled at " +
                              std::to_string(signal.source.sampleRateHz) +
                              " Hz (narrow band): the aligners work on 16 kHz speech and place "
                              "words about 10 ms less accurately here; use the original "
                              "recording if there is a wider-band one");
  }
  align::AlignInput input;
  input.signal = &signal;
  input.words = words;
  input.sourceName = audioPath.string();
  input.language = core::language(impl_->options.g2p.language).code;
  // "take1.txt line 3"; a script typed on a manifest line is named by that line alone.
  const auto lineOf = [&](const core::ScriptWord& w) {
    return scriptNamesLine ? scriptName : scriptName + " line " + std::to_string(w.line);
  };
  for (const auto& note : impl_->phonemizer.lexiconNotes()) out.diagnostics.push_back(note);
  std::set<std::string> ruleWordsNoted;  // one note per spelling, at its first line
  // In a language without a pronunciation dictionary (Italian) the letter rules are how every
  // word is read, not a fallback worth a note per word: one note says so.
  const core::Language& language = core::language(impl_->options.g2p.language);
  std::size_t ruleWordsUnnoted = 0;
  for (const auto& w : words) {
    try {
      input.pronunciations.push_back(impl_->phonemizer.pronounce(w.text));
    } catch (const InputError& e) {  // which script, which line: the message is the phonemizer's
      throw ScriptWordError(lineOf(w), e.what());
    }
    if (const auto& skipped = input.pronunciations.back().skippedLetters;
        !skipped.empty() && ruleWordsNoted.count(w.text) == 0) {
      out.diagnostics.push_back("word '" + w.text + "' (" + lineOf(w) + "): no letter rule of " +
                                core::language(impl_->options.g2p.language).name + " reads " + skipped +
                                "; left out of its pronunciation. Give the word in a --lexicon file, "
                                "or choose the script's --language");
    }
    if (input.pronunciations.back().source == core::PronunciationSource::Rules &&
        ruleWordsNoted.insert(w.text).second) {
      if (!language.cmudict) {
        ++ruleWordsUnnoted;
      } else {
        out.diagnostics.push_back("word '" + w.text + "' (" + lineOf(w) +
                                  "): letter rules (not in dictionary); add it to a --lexicon "
                                  "file if it sounds wrong");
      }
    }
  }
  if (ruleWordsUnnoted > 0) {
    out.diagnostics.push_back(std::to_string(ruleWordsUnnoted) + (ruleWordsUnnoted == 1 ? " word" : " words") +
                              " read by the " + language.name +
                              " letter rules (docs/languages.md); add any that sound wrong to a --lexicon file");
  }
  progress.update(span * 0.35, "aligning");
  progress.startTicking();  // the aligners report no progress of their own: show time passing
  if (correctionsPath) {
    readingsOfCorrections(impl_->phonemizer, *correctionsPath, impl_->options.fps, input, out, lineOf);
    words = input.words;
    auto corrected = alignWithCorrections(*impl_->aligner, input, *correctionsPath, historyPath,
                                          impl_->options.fps);
    out.chart = std::move(corrected.chart);
    out.corrections = std::move(corrected.plan);
    out.diagnostics.insert(out.diagnostics.end(), corrected.diagnostics.begin(),
                           corrected.diagnostics.end());
  } else {
    std::string note;
    alignWithReadings(*impl_->aligner, impl_->phonemizer, signal, input, out, note, lineOf);
    words = input.words;
    if (!note.empty()) out.diagnostics.push_back(std::move(note));
  }
  if (correctionsPath) {
    if (std::string note = impl_->aligner->lastNote(); !note.empty()) out.diagnostics.push_back(std::move(note));
  }
  applyScriptMarkup(words, out.corrections, out);
  if (impl_->calibration) core::applyCalibration(out.chart, *impl_->calibration, out.audioSec);
  // The aligner's mark (may not match) is kept aside; the chart's flag becomes the calibrated
  // timing flag, which takes the mark as one piece of its evidence (timing_flags.hpp).
  out.mayNotMatch.resize(out.chart.words.size());
  for (std::size_t i = 0; i < out.chart.words.size(); ++i) {
    out.mayNotMatch[i] = out.chart.words[i].flagged && out.chart.words[i].source != core::TimingSource::Locked;
  }
  std::vector<double> phoneLevels;
  out.flagEvidence = timingEvidence(out.chart, out.mayNotMatch, signal, &phoneLevels);
  applyTimingFlags(out.chart, out.flagEvidence, defaultTimingFlagRule());
  out.phoneLevelDb = relativePhoneLevels(std::move(phoneLevels), out.chart);
  if (impl_->options.browsProsody) out.wordProsody = wordProsody(signal, out.chart);
  out.pronunciations = std::move(input.pronunciations);
  core::useChartVariants(out.chart, out.pronunciations);  // the classic keys say what was heard
  out.alignerUsed = impl_->aligner->name();
  if (const auto& code = core::language(impl_->options.g2p.language).code; code != "en") out.chart.language = code;
  progress.stopTicking();
  if (&progress == &ownBar) {
    progress.finish("aligned");
  } else {
    progress.update(span, "aligned");
  }
  return out;
}

core::Animation Session::animate(const AlignOutcome& aligned) const {
  core::Animation animation = animateVisemes(aligned);
  core::ExpressionOptions eopts;
  eopts.lineEmotion = impl_->options.emotion;
  eopts.lineIntensity = impl_->options.emotionIntensity;
  eopts.blinks = impl_->options.blinks;
  eopts.questionCue = impl_->options.questionCue;
  eopts.questionEnds = aligned.questionEnds;
  if (impl_->options.browsProsody) eopts.prosody = aligned.wordProsody;
  if (aligned.audioSec > 0.0) eopts.maxEndSec = aligned.audioSec;
  animation.expressionNode = impl_->options.expressionBlendshape;
  core::addExpressionLayer(animation, aligned.chart, impl_->schema, impl_->expressionMap, eopts);
  return animation;
}

core::Animation Session::animateVisemes(const AlignOutcome& aligned) const {
  core::KeyframeOptions kopts;
  kopts.fps = impl_->options.fps;
  kopts.dominance = impl_->options.dominance;
  kopts.leadMs = impl_->options.leadMs;
  kopts.articulation = impl_->options.articulation;
  kopts.phoneLevelDb = aligned.phoneLevelDb;
  kopts.blendshapeNode = impl_->options.blendshapeNode;
  return impl_->strategy->animate(aligned.chart, aligned.pronunciations, impl_->schema, impl_->targets, kopts);
}

void Session::noteExpressionTargets(const core::Animation& animation, std::vector<std::string>& diagnostics) const {
  const SyncOptions& o = impl_->options;
  const core::EmotionPose* asked = o.emotion.empty() ? nullptr : core::findEmotion(o.emotion);
  if (asked && core::missingExpressionTargets(*asked, {}).empty()) asked = nullptr;  // neutral shows anywhere
  // Which expression targets a rig lacks: `available` its names; an emotion the user asked for
  // by name that it cannot show at all is an error, anything less a note.
  const auto check = [&](const std::vector<std::string>& available, const std::string& rig) {
    std::vector<std::string> missing;
    for (const auto& t : animation.expressionTracks) {
      if (std::find(available.begin(), available.end(), t.target) == available.end()) missing.push_back(t.target);
    }
    if (asked) {
      std::vector<std::string> mapped;  // the rig's names for the emotion's targets
      const auto& all = core::expressionTargets();
      for (std::size_t i = 0; i < all.size(); ++i) {
        if (asked->weights[i] > 0.0 && !impl_->expressionMap.targets[i].empty()) mapped.push_back(impl_->expressionMap.targets[i]);
      }
      bool any = false;
      for (const auto& m : mapped) any = any || std::find(available.begin(), available.end(), m) != available.end();
      if (!any) {
        SettingProblem problem;
        problem.kind = SettingProblem::Kind::EmotionNotOnRig;
        problem.value = o.emotion;
        problem.emotion = asked->name;
        problem.rig = rig;
        problem.names = core::missingExpressionTargets(*asked, {});
        throw SettingError<InvalidArgument>(std::move(problem));
      }
    }
    if (!missing.empty()) {
      diagnostics.push_back(rig + " has no morph target " + core::joined(missing, ", ") +
                            ": those expressions are not keyed there, the visemes are (docs/emotions.md)");
    }
  };
  if (!animation.expressionMissing.empty()) {
    diagnostics.push_back("expression map: no rig target for " + core::joined(animation.expressionMissing, ", ") +
                          "; those expressions are not keyed");
  }
  if (asked) {
    std::vector<std::string> all;
    for (const auto& t : impl_->expressionMap.targets) {
      if (!t.empty()) all.push_back(t);
    }
    check(all, "the expression map");
  }
  if (std::find(impl_->writtenFormats.begin(), impl_->writtenFormats.end(), "glb") != impl_->writtenFormats.end() &&
      (asked || !animation.expressionTracks.empty())) {
    check(formats::glbTargetNames(exportContext(AlignOutcome{}, animation, {}, {})), o.rigGlb ? "--rig " + o.rigGlb->string() : std::string("the demo head"));
  }
}

std::string reviewAdvice(const std::string& command) {
  return "; " + command + " --review lists them all, sync --corrections fixes them";
}

formats::ExportContext Session::exportContext(const AlignOutcome& aligned, const core::Animation& animation,
                                              const std::filesystem::path& audioPath, const std::string& name) const {
  formats::ExportContext context;
  context.chart = aligned.chart;
  context.animation = animation;
  context.schema = impl_->schema;
  context.targets = impl_->targets;
  context.audioPath = audioPath;
  context.name = name;
  context.fps = impl_->options.fps;
  context.pronunciations = aligned.pronunciations;
  context.audioSec = aligned.audioSec;
  context.rigGlb = impl_->options.rigGlb;
  return context;
}

SyncResult Session::run(const SyncRequest& request) const {
  checkOutputDir(request.outDir);
  FileProgress bar(impl_->options.progress, request.audioPath.filename().string());
  const RunProgressScope barScope(&bar);
  const std::string name = request.outputName.empty() ? request.audioPath.stem().string() : request.outputName;
  checkOutputName(name);
  const std::filesystem::path historyPath = timingHistoryPath(request.outDir, name);
  AlignOutcome aligned = alignWords(request.audioPath, request.scriptText, request.scriptName,
                                    request.correctionsPath, historyPath, request.scriptNamesLine);
  // The review report is written with --review and always with --corrections (below).
  const bool reviewWritten = impl_->options.review || aligned.corrections.has_value();
  const std::size_t notesBefore = aligned.diagnostics.size();
  noteDoubtfulWords(aligned, aligned.diagnostics,
                    reviewWritten ? "; " + name + ".review.txt lists them all, sync --corrections fixes them"
                                  : reviewAdvice("sync"),
                    kDoubtfulWordsListed);
  const bool advisesReview = !reviewWritten && aligned.diagnostics.size() > notesBefore &&
                             aligned.diagnostics[notesBefore].ends_with(reviewAdvice("sync"));
  bar.update(0.88, "keyframing");
  const core::Animation animation = animate(aligned);

  SyncResult result;
  result.chart = aligned.chart;
  result.alignerUsed = aligned.alignerUsed;
  result.audioSec = aligned.audioSec;
  result.diagnostics = aligned.diagnostics;
  result.corrections = aligned.corrections;
  if (advisesReview) result.reviewAdviceNote = notesBefore;
  double conf = 0.0;
  for (const auto& w : result.chart.words) {
    conf += w.confidence;
    if (w.flagged) ++result.flaggedWords;
  }
  result.meanConfidence = result.chart.words.empty() ? 0.0 : conf / double(result.chart.words.size());
  noteExpressionTargets(animation, result.diagnostics);
  bar.update(0.92, "writing files");
  // -o and a sub-folder NAME names are created with the files, as part of their set.
  const CorrectionPlan* plan = result.corrections ? &*result.corrections : nullptr;
  auto files = formats::renderFormats(exportContext(aligned, animation, request.audioPath, name),
                                     formats::selectFormats(impl_->writtenFormats), request.outDir);
  if (!impl_->skippedFormats.empty()) {
    std::vector<std::string> skipped;
    for (const formats::Format* f : impl_->skippedFormats) skipped.push_back(name + f->extension);
    result.diagnostics.push_back(core::joined(skipped, ", ") + " not written: " + impl_->skippedWhy);
  }
  for (const auto& f : files) result.written.push_back(f.first);
  // What a later --corrections file made from these outputs is compared with.
  TimingRecord record;
  record.fps = impl_->options.fps;
  for (const auto& w : result.chart.words) {
    core::TimedWord t;
    t.text = w.text;
    t.startSec = w.startSec;
    t.endSec = w.endSec;
    record.words.push_back(std::move(t));
  }
  record.edits = plan ? plan->edits : std::vector<WordEdit>(record.words.size(), WordEdit::Aligned);
  // Phones too: a word kept in a later correction comes back with exactly these phones.
  for (const auto& p : result.chart.phones) {
    if (p.wordIndex < 0 || std::size_t(p.wordIndex) >= record.words.size()) continue;
    core::TimedPhone t;
    t.phone = p.phone;
    t.startSec = p.startSec;
    t.endSec = p.endSec;
    t.wordIndex = p.wordIndex;
    record.phones.push_back(std::move(t));
  }
  if (auto history = updatedTimingHistory(historyPath, std::move(record))) {
    files.emplace_back(historyPath, std::move(*history));
  }
  // The review report (docs/corrections.md): where to listen first, and what corrections did.
  if (plan || impl_->options.review) {
    const auto review = buildReview(result.chart, plan);
    for (const auto& [ext, text] : {std::pair{".review.tsv", formatReviewTsv(review)},
                                    std::pair{".review.txt", formatReviewText(review, name, plan)}}) {
      files.emplace_back(request.outDir / (name + ext), text);
      result.written.push_back(request.outDir / (name + ext));
    }
  }
  // One set, with the folders it needs: a folder where a file should go, a full disk or Ctrl-C
  // leaves none of it new, and no folder made for it.
  core::writeFilesAtomically(files, /*createFolders=*/true);
  bar.finish("written");
  result.aligned = std::move(aligned);
  return result;
}

}  // namespace speaku2::pipeline
