#include "speaku2/pipeline/eval.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <optional>
#include <sstream>

#include "progress.hpp"
#include "speaku2/core/calibration.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/phoneme.hpp"
#include "speaku2/core/script.hpp"
#include "speaku2/core/text.hpp"
#include "speaku2/core/viseme_schema.hpp"
#include "speaku2/formats/textgrid_reader.hpp"
#include "speaku2/pipeline/batch.hpp"
#include "speaku2/pipeline/motion_report.hpp"
#include "speaku2/pipeline/recognised_script.hpp"
#include "speaku2/pipeline/timing_flags.hpp"

namespace speaku2::pipeline {
namespace {

/// What Session's note on doubtful words (session.cpp) says when it doubts the script.
constexpr std::string_view kScriptDoubtedNote = "the script may not be this recording's";

/// Viseme agreement is measured on a 100 fps grid (10 ms frames): finer than any animation rate,
/// and the same whatever --fps the keys were made at, so runs at different rates compare.
constexpr double kAgreementFps = 100.0;

std::vector<LabelWord> readLabels(const std::filesystem::path& path) {
  std::vector<LabelWord> out;
  std::istringstream in(core::readTextFile(path));
  std::string line;
  int lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream row(line);
    LabelWord w;
    std::string a, b;
    if (!std::getline(row, a, '\t') || !std::getline(row, b, '\t') || !std::getline(row, w.word)) {
      throw InputError("labels: " + path.string() + ": line " + std::to_string(lineNo) +
                       ": expected start<TAB>end<TAB>label");
    }
    try {
      w.startSec = std::stod(a);
      w.endSec = std::stod(b);
    } catch (const std::exception&) {
      throw InputError("labels: " + path.string() + ": line " + std::to_string(lineNo) +
                       ": non-numeric time");
    }
    out.push_back(w);
  }
  return out;
}

/// Per-10 ms-frame viseme group from phone segments; -1 = silence/rest, -2 = unscorable (spn).
std::vector<int> visemeFrames(const std::vector<LabelWord>& phones, const core::VisemeSchema& schema,
                              std::size_t frames) {
  std::vector<int> out(frames, -1);
  for (const auto& p : phones) {
    std::string ph = p.word;
    std::transform(ph.begin(), ph.end(), ph.begin(), [](unsigned char c) { return char(std::toupper(c)); });
    int group = -1;
    if (ph == "SPN") {
      group = -2;
    } else if (ph != "SIL" && ph != "SP" && !ph.empty()) {
      const auto plus = ph.find('+');
      if (plus != std::string::npos) ph = ph.substr(0, plus);
      const auto parsed = core::phonemeFromArpabet(ph);
      if (!parsed) {
        group = -2;
      } else {
        try {
          group = schema.groupOf(*parsed);
        } catch (const Error&) {
          group = -2;
        }
      }
    }
    if (group == schema.restGroup) group = -1;
    const auto a = std::size_t(std::max(0.0, std::round(p.startSec * kAgreementFps)));
    const auto b = std::min(frames, std::size_t(std::max(0.0, std::round(p.endSec * kAgreementFps))));
    for (std::size_t f = a; f < b; ++f) out[f] = group;
  }
  return out;
}

/// The chart's phones; for an aligner that gives none (the naive baseline), each word's
/// phonemes spread evenly over the word, as the classic keyframe strategy does (holds keep the
/// previous phoneme).
std::vector<LabelWord> predictedPhones(const AlignOutcome& out) {
  std::vector<LabelWord> phones;
  if (!out.chart.phones.empty()) {
    for (const auto& p : out.chart.phones) phones.push_back({p.startSec, p.endSec, p.phone});
    return phones;
  }
  for (std::size_t w = 0; w < out.chart.words.size() && w < out.pronunciations.size(); ++w) {
    const auto& word = out.chart.words[w];
    const auto& slots = out.pronunciations[w].slots;
    if (slots.empty()) continue;
    const double step = (word.endSec - word.startSec) / double(slots.size());
    std::string previous = "SIL";
    for (std::size_t k = 0; k < slots.size(); ++k) {
      const std::string ph = slots[k].hold ? previous : std::string(core::toArpabet(slots[k].phoneme));
      phones.push_back({word.startSec + double(k) * step, word.startSec + double(k + 1) * step, ph});
      previous = ph;
    }
  }
  return phones;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : (v[m - 1] + v[m]) / 2;
}


}  // namespace

std::string normalizeToken(std::string_view word) {
  std::string out;
  for (unsigned char c : word) {
    if (std::isalnum(c)) out.push_back(char(std::tolower(c)));
    else if (c == '\'') out.push_back('\'');
    else if (c >= 0x80) out.push_back(char(c));  // keep UTF-8 letters as they are
  }
  while (!out.empty() && out.front() == '\'') out.erase(out.begin());
  while (!out.empty() && out.back() == '\'') out.pop_back();
  return out;
}

namespace {

/// Equal after normalisation, or equal once apostrophes are dropped: tools spell contractions
/// differently ("im" vs "i'm").
bool sameToken(const std::string& a, const std::string& b) {
  if (a == b) return true;
  std::string x, y;
  for (char c : a) if (c != '\'') x.push_back(c);
  for (char c : b) if (c != '\'') y.push_back(c);
  return !x.empty() && x == y;
}

/// A run of predicted words [first, first+count) that may stand for one label word written as
/// `asOne` (the typed token, "etc."), or as the run's words joined ("wood"+"cutters").
struct Group {
  std::size_t first = 0, count = 0;
  std::string typed, joined;  ///< normalised
};

/// Edit-distance alignment (substitution, insertion, deletion cost 1; a match or a whole group
/// matching one label word costs 0), traced back into matches in order.
std::vector<WordMatch> alignTokens(const std::vector<std::string>& a, const std::vector<std::string>& b,
                                   const std::vector<Group>& groups) {
  const std::size_t n = a.size(), m = b.size();
  // groupEndingAt[i]: the group whose last word is a[i - 1], if any.
  std::vector<const Group*> groupEndingAt(n + 1, nullptr);
  for (const auto& g : groups) {
    if (g.count >= 2 && g.first + g.count <= n) groupEndingAt[g.first + g.count] = &g;
  }
  enum Step : unsigned char { kNone, kDiag, kUp, kLeft, kGroup };
  std::vector<std::vector<int>> d(n + 1, std::vector<int>(m + 1, 0));
  std::vector<std::vector<Step>> how(n + 1, std::vector<Step>(m + 1, kNone));
  for (std::size_t i = 1; i <= n; ++i) { d[i][0] = int(i); how[i][0] = kUp; }
  for (std::size_t j = 1; j <= m; ++j) { d[0][j] = int(j); how[0][j] = kLeft; }
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      int best = d[i - 1][j - 1] + (sameToken(a[i - 1], b[j - 1]) ? 0 : 1);
      Step step = kDiag;
      if (const Group* g = groupEndingAt[i];
          g && (sameToken(g->typed, b[j - 1]) || sameToken(g->joined, b[j - 1])) &&
          d[g->first][j - 1] < best) {
        best = d[g->first][j - 1];
        step = kGroup;
      }
      if (d[i - 1][j] + 1 < best) { best = d[i - 1][j] + 1; step = kUp; }
      if (d[i][j - 1] + 1 < best) { best = d[i][j - 1] + 1; step = kLeft; }
      d[i][j] = best;
      how[i][j] = step;
    }
  }
  std::vector<WordMatch> out;
  std::size_t i = n, j = m;
  while (i > 0 && j > 0) {
    switch (how[i][j]) {
      case kDiag:
        if (sameToken(a[i - 1], b[j - 1])) out.push_back({i - 1, i - 1, j - 1});
        --i;
        --j;
        break;
      case kGroup: {
        const Group* g = groupEndingAt[i];
        out.push_back({g->first, i - 1, j - 1});
        i = g->first;
        --j;
        break;
      }
      case kUp: --i; break;
      default: --j; break;
    }
  }
  std::reverse(out.begin(), out.end());
  return out;
}

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> matchWords(const std::vector<std::string>& pred,
                                                            const std::vector<std::string>& lab) {
  std::vector<std::string> a, b;
  for (const auto& w : pred) a.push_back(normalizeToken(w));
  for (const auto& w : lab) b.push_back(normalizeToken(w));
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (const auto& mt : alignTokens(a, b, {})) pairs.emplace_back(mt.predictedFirst, mt.label);
  return pairs;
}

std::vector<WordMatch> matchScriptWords(const std::vector<core::ScriptWord>& script,
                                        const std::vector<std::string>& labels) {
  std::vector<std::string> a, b;
  for (const auto& w : script) a.push_back(normalizeToken(w.text));
  for (const auto& w : labels) b.push_back(normalizeToken(w));
  std::vector<Group> groups;
  for (std::size_t i = 0; i < script.size();) {
    std::size_t k = i + 1;
    while (k < script.size() && script[k].tokenIndex == script[i].tokenIndex) ++k;
    if (k - i >= 2) {
      Group g{i, k - i, normalizeToken(script[i].typed), ""};
      for (std::size_t t = i; t < k; ++t) g.joined += a[t];
      groups.push_back(std::move(g));
    }
    i = k;
  }
  return alignTokens(a, b, groups);
}

double FileScore::meanMs() const {
  if (errorsMs.empty()) return 0.0;
  double s = 0.0;
  for (double e : errorsMs) s += e;
  return s / double(errorsMs.size());
}

namespace {

/// One labelled recording, aligned (or not).
struct AlignedFile {
  std::string stem;
  std::string base;  ///< folder/stem
  std::vector<LabelWord> labels;
  std::optional<std::vector<LabelWord>> phoneLabels;  ///< for viseme agreement, when labelled
  std::string scriptText;
  std::optional<AlignOutcome> outcome;
  std::string error;  ///< set when it could not be aligned
  double alignSec = 0.0;
};

AlignedFile alignFile(const Session& session, const std::filesystem::path& wav, bool recognise) {
  AlignedFile f;
  f.stem = wav.stem().string();
  f.base = (wav.parent_path() / wav.stem()).string();
  namespace fs = std::filesystem;
  // A label file that does not read fails this file (the table's failed column, exit 4), as
  // batch isolates a bad line; the others are still scored.
  try {
  if (fs::exists(f.base + ".words.tsv")) {
    f.labels = readLabels(f.base + ".words.tsv");
    if (f.labels.empty()) {  // it was scored as a file of no words
      throw InputError("labels: " + f.base + ".words.tsv: no labelled words; label the recording's words "
                       "(start<TAB>end<TAB>word) or move it out of the folder");
    }
    if (fs::exists(f.base + ".phones.tsv")) f.phoneLabels = readLabels(f.base + ".phones.tsv");
  } else {
    // A Praat or MFA TextGrid: its word tier, and its phones tier when it has one.
    const std::string path = f.base + ".TextGrid";
    const auto chart = formats::textGridToChart(formats::readTextGrid(path), path);
    for (const auto& w : chart.words) f.labels.push_back({w.startSec, w.endSec, w.text});
    if (!chart.phones.empty()) {
      f.phoneLabels.emplace();
      for (const auto& p : chart.phones) f.phoneLabels->push_back({p.startSec, p.endSec, p.phone});
    }
  }
  } catch (const Error& e) {
    f.labels.clear();
    f.phoneLabels.reset();
    f.error = e.what();
    return f;
  }
  try {
    const auto t0 = std::chrono::steady_clock::now();
    f.scriptText = recognise ? recogniseScript(wav, session.options().g2p.language) : core::readScriptFile(f.base + ".txt");
    f.outcome = session.align(wav, f.scriptText, recognise ? f.stem + " (recognised)" : f.base + ".txt");
    f.alignSec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  } catch (const Error& e) {
    f.error = e.what();
  }
  return f;
}

/// The labels as phones for core::measureMotion.
std::vector<core::TimedPhone> asPhones(const std::vector<LabelWord>& labels) {
  std::vector<core::TimedPhone> phones;
  for (const auto& l : labels) phones.push_back({l.word, l.startSec, l.endSec, -1, 1.0});
  return phones;
}

/// The kind of label word i's start (`start`) or end, judged on the labels.
LabelBoundary labelBoundary(const std::vector<LabelWord>& labels, std::size_t i, bool start) {
  if (start) {
    if (i == 0) return LabelBoundary::FirstStart;
    return labels[i].startSec - labels[i - 1].endSec >= kLabelPauseSec ? LabelBoundary::PauseStart
                                                                        : LabelBoundary::Connected;
  }
  if (i + 1 == labels.size()) return LabelBoundary::LastEnd;
  return labels[i + 1].startSec - labels[i].endSec >= kLabelPauseSec ? LabelBoundary::PauseEnd
                                                                      : LabelBoundary::Connected;
}

/// The class of word w's first (start) or last phone in the chart, "" when it has none.
std::string edgePhoneClass(const core::TimingChart& chart, std::size_t w, bool start) {
  const core::TimedPhone* found = nullptr;
  for (const auto& p : chart.phones) {
    if (p.wordIndex != int(w)) continue;
    if (!found || (start ? p.startSec < found->startSec : p.endSec >= found->endSec)) found = &p;
  }
  return found ? core::phoneClass(found->phone) : std::string();
}

/// Scores `out` (the file's alignment, calibrated or not) against the file's labels; with
/// `animator`, also the motion of the keys it makes of `out` against the phone labels.
FileScore scoreFile(const AlignedFile& f, const AlignOutcome* out, const core::VisemeSchema& schema,
                    const Session* animator) {
  FileScore fsc;
  fsc.name = f.stem;
  fsc.labelWords = f.labels.size();
  fsc.alignSec = f.alignSec;
  if (!out) {
    fsc.error = f.error;
    return fsc;
  }
  fsc.audioSec = out->audioSec;
  for (const auto& note : out->diagnostics) fsc.scriptDoubted |= note.find(kScriptDoubtedNote) != std::string::npos;
  std::vector<std::string> lw;
  for (const auto& w : f.labels) lw.push_back(w.word);
  // The script's tokens tell which chart words one typed token became ("etc." -> et
  // cetera), so a label that keeps the token whole still matches.
  auto script = core::tokenizeScript(f.scriptText, f.base + ".txt", nullptr,
                                     out->chart.language.empty() ? "en" : out->chart.language);
  if (script.size() != out->chart.words.size()) {  // not the aligner's words: match as is
    script.clear();
    for (std::size_t i = 0; i < out->chart.words.size(); ++i) {
      script.push_back({out->chart.words[i].text, out->chart.words[i].text, i, false, 1});
    }
  }
  for (const auto& mt : matchScriptWords(script, lw)) {
    const auto& first = out->chart.words[mt.predictedFirst];
    const auto& last = out->chart.words[mt.predictedLast];
    const auto& label = f.labels[mt.label];
    fsc.errorsMs.push_back(std::abs(first.startSec - label.startSec) * 1000.0);
    fsc.errorsMs.push_back(std::abs(last.endSec - label.endSec) * 1000.0);
    {
      const bool off = std::max(fsc.errorsMs.end()[-2], fsc.errorsMs.back()) > kFlagOffMs;
      bool flagged = false;
      for (std::size_t w = mt.predictedFirst; w <= mt.predictedLast; ++w) flagged |= out->chart.words[w].flagged;
      fsc.offWords += off;
      fsc.flaggedWords += flagged;
      fsc.flaggedOffWords += off && flagged;
      FileScore::FlagSample sample;
      if (mt.predictedFirst < out->flagEvidence.size()) sample.evidence = out->flagEvidence[mt.predictedFirst];
      sample.off = off;
      sample.flagged = flagged;
      fsc.flagSamples.push_back(std::move(sample));
    }
    fsc.kindErrors.push_back({labelBoundary(f.labels, mt.label, true), first.startSec - label.startSec,
                              edgePhoneClass(out->chart, mt.predictedFirst, true)});
    fsc.kindErrors.push_back({labelBoundary(f.labels, mt.label, false), last.endSec - label.endSec,
                              edgePhoneClass(out->chart, mt.predictedLast, false)});
    // Only what a calibration can move is measured for one.
    if (core::calibrationMoves(first)) {
      fsc.boundaries.push_back({core::boundaryKind(out->chart, mt.predictedFirst, true),
                                first.startSec - label.startSec,
                                core::boundaryClass(out->chart, mt.predictedFirst, true)});
    }
    if (core::calibrationMoves(last)) {
      fsc.boundaries.push_back({core::boundaryKind(out->chart, mt.predictedLast, false),
                                last.endSec - label.endSec,
                                core::boundaryClass(out->chart, mt.predictedLast, false)});
    }
    ++fsc.matched;
  }
  if (f.phoneLabels) {
    const auto frames = std::size_t(std::ceil(out->audioSec * kAgreementFps));
    const auto truth = visemeFrames(*f.phoneLabels, schema, frames);
    const auto pred = visemeFrames(predictedPhones(*out), schema, frames);
    std::size_t agree = 0, n = 0;
    for (std::size_t i = 0; i < frames; ++i) {
      if (truth[i] == -2) continue;
      ++n;
      if (truth[i] == pred[i]) ++agree;
    }
    fsc.visemeFrames = n;
    fsc.visemeAgreement = n ? double(agree) / double(n) : 0.0;
    if (animator) {
      fsc.motion = core::measureMotion(animator->animate(*out), animator->schema(), asPhones(*f.phoneLabels),
                                       out->audioSec);
    }
  }
  return fsc;
}

/// The set's totals from its files' scores.
void summarize(SetScore& set) {
  std::vector<double> all;
  double alignSec = 0.0, audioSec = 0.0, agree = 0.0;
  for (const auto& f : set.files) {
    set.labelWords += f.labelWords;
    set.missed += f.labelWords - f.matched;
    if (!f.error.empty()) ++set.failedFiles;
    all.insert(all.end(), f.errorsMs.begin(), f.errorsMs.end());
    alignSec += f.alignSec;
    audioSec += f.audioSec;
    agree += f.visemeAgreement * double(f.visemeFrames);
    set.visemeFrames += f.visemeFrames;
    if (f.motion) {
      set.motion += *f.motion;
      ++set.motionFiles;
    }
    if (f.error.empty() && f.meanMs() > set.worstFileMeanMs) {
      set.worstFileMeanMs = f.meanMs();
      set.worstFile = f.name;
    }
  }
  if (!all.empty()) {
    double s = 0.0;
    std::size_t w20 = 0, w50 = 0, w100 = 0;
    for (double e : all) {
      s += e;
      w20 += e <= 20.0;
      w50 += e <= 50.0;
      w100 += e <= 100.0;
    }
    const double n = double(all.size());
    set.meanMs = s / n;
    set.medianMs = median(all);
    set.within20 = double(w20) / n;
    set.within50 = double(w50) / n;
    set.within100 = double(w100) / n;
  }
  set.visemeAgreement = set.visemeFrames ? std::round(agree) / double(set.visemeFrames) : 0.0;
  set.realTimeFactor = audioSec > 0 ? alignSec / audioSec : 0.0;
}

/// The set scored again with a calibration estimated, for each file, on the files of the
/// other folds (file k of the set is in fold k mod `folds`): what calibrating the aligner to
/// this set's labelling convention gives on lines it was not measured on.
SetScore crossCalibrated(const SetScore& plain, const std::vector<AlignedFile>& files, std::size_t folds,
                         const std::string& aligner, const core::VisemeSchema& schema, const Session* animator) {
  SetScore set;
  // More folds than files leave folds empty: it is one file per fold (leave one out), and the
  // name says so rather than the number asked for.
  if (files.size() >= 2) folds = std::min(folds, files.size());
  set.name = plain.name + " calibrated (" + std::to_string(folds) + "-fold)";
  // One calibration per fold, from the boundaries of every file outside it.
  std::vector<std::optional<core::Calibration>> ofFold(folds);
  for (std::size_t fold = 0; fold < folds; ++fold) {
    std::vector<core::BoundaryError> others;
    for (std::size_t j = 0; j < files.size(); ++j) {
      if (j % folds == fold) continue;
      const auto& b = plain.files[j].boundaries;
      others.insert(others.end(), b.begin(), b.end());
    }
    if (!others.empty()) ofFold[fold] = core::calibrate(others, aligner);
  }
  for (std::size_t k = 0; k < files.size(); ++k) {
    const auto& calibration = ofFold[k % folds];
    if (!files[k].outcome || !calibration) {
      set.files.push_back(plain.files[k]);
      continue;
    }
    AlignOutcome calibrated = *files[k].outcome;
    core::applyCalibration(calibrated.chart, *calibration, calibrated.audioSec);
    set.files.push_back(scoreFile(files[k], &calibrated, schema, animator));
  }
  summarize(set);
  return set;
}

}  // namespace

namespace {
/// What keeps the recording `audio` out of a labelled set: "no NAME.txt", "no NAME.words.tsv
/// or NAME.TextGrid", or "" when it has both.
std::string missingLabelFile(const std::filesystem::path& audio) {
  namespace fs = std::filesystem;
  const std::string base = (audio.parent_path() / audio.stem()).string();
  const std::string stem = audio.stem().string();
  std::error_code ec;
  if (!fs::exists(base + ".txt", ec)) return "no " + stem + ".txt";
  if (!fs::exists(base + ".words.tsv", ec) && !fs::exists(base + ".TextGrid", ec)) {
    return "no " + stem + ".words.tsv or " + stem + ".TextGrid";
  }
  return {};
}
}  // namespace

std::string unlabelledNote(const EvalOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(options.dataDir, ec)) return {};
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(options.dataDir, ec)) {
    const auto& p = e.path();
    if (!isAudioExtension(p)) continue;
    const std::string name = p.stem().string();
    if (!options.prefixes.empty() &&
        std::none_of(options.prefixes.begin(), options.prefixes.end(),
                     [&](const std::string& prefix) { return name.rfind(prefix, 0) == 0; })) {
      continue;
    }
    if (std::string why = missingLabelFile(p); !why.empty()) left.push_back(p.filename().string() + " (" + why + ")");
  }
  if (left.empty()) return {};
  std::sort(left.begin(), left.end());
  constexpr std::size_t kNamed = 5;
  std::string note = options.command + ": " + std::to_string(left.size()) +
                     (left.size() == 1 ? " recording" : " recordings") + " in " + options.dataDir.string() +
                     " left out, without a script or labels: ";
  for (std::size_t i = 0; i < std::min(left.size(), kNamed); ++i) note += (i ? ", " : "") + left[i];
  if (left.size() > kNamed) note += ", and " + std::to_string(left.size() - kNamed) + " more";
  return note;
}

std::string mismatchedLabelsNote(const std::vector<SetScore>& sets, const std::string& command) {
  std::vector<std::string> named;
  std::size_t count = 0;
  for (const auto& set : sets) {
    for (const auto& f : set.files) {
      if (!f.error.empty() || f.labelWords < 2 || 2 * f.matched >= f.labelWords) continue;
      if (++count <= 3) {
        named.push_back(f.name + ": " + std::to_string(f.matched) + " of " + std::to_string(f.labelWords) +
                        " labelled words found in " + f.name + ".txt");
      }
    }
  }
  if (count == 0) return {};
  const bool one = count == 1;
  return command + ": the labels of " + std::to_string(count) + (one ? " recording do" : " recordings do") +
         " not match " + (one ? "its script (" : "their scripts (") + core::joined(named, "; ") +
         (count > named.size() ? "; ..." : "") + "); " + (one ? "its" : "their") +
         " missed words and errors measure the labels, not the aligner: check that NAME.words.tsv or "
         "NAME.TextGrid labels the recording NAME.wav and that NAME.txt is its script";
}

std::vector<SetScore> evaluate(const Session& session, const EvalOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(options.dataDir, ec)) {
    throw InputError(options.command + ": " + options.dataDir.string() +
                     " is not a folder; give the folder that holds NAME.wav, NAME.txt and "
                     "NAME.words.tsv (e.g. ../shared/data/dev)");
  }
  if (options.calibrationFolds == 1) {
    throw InvalidArgument("eval: --calibrate-folds 1 would measure the calibration on the lines it scores; give 2 or more");
  }
  if (options.calibrationFolds > 1 && session.options().calibrationPath) {
    throw InvalidArgument("eval: --calibrate-folds measures its own calibrations; leave out --calibration");
  }
  std::vector<fs::path> wavs;
  std::vector<std::string> excluded;
  for (const auto& e : fs::directory_iterator(options.dataDir)) {
    const auto& p = e.path();
    if (!isAudioExtension(p)) continue;
    if (!missingLabelFile(p).empty()) continue;  // unlabelledNote() names it
    if (std::find(options.exclude.begin(), options.exclude.end(), p.stem().string()) !=
        options.exclude.end()) {
      excluded.push_back(p.stem().string());
      continue;
    }
    wavs.push_back(p);
  }
  for (const auto& name : options.exclude) {
    if (std::find(excluded.begin(), excluded.end(), name) == excluded.end()) {
      throw InputError(options.command + ": --exclude " + name + ": " + options.dataDir.string() +
                       " has no labelled recording of that name (give the file name without "
                       ".wav, e.g. lj_LJ001-0026)");
    }
  }
  std::sort(wavs.begin(), wavs.end());
  const std::vector<std::string> prefixes = options.prefixes.empty() ? std::vector<std::string>{""} : options.prefixes;
  const core::VisemeSchema schema = core::loadSchema(options.schema);
  std::vector<SetScore> sets;
  std::size_t todo = 0, done = 0;
  for (const auto& prefix : prefixes) {
    for (const auto& wav : wavs) todo += wav.stem().string().rfind(prefix, 0) == 0;
  }
  detail::FileProgress progress(options.progress, "eval");
  for (const auto& prefix : prefixes) {
    SetScore set;
    // Without a prefix the set is the whole folder, named after it ("synth").
    set.name = prefix.empty() ? options.dataDir.lexically_normal().filename().string() : prefix;
    if (set.name.empty()) set.name = options.dataDir.lexically_normal().parent_path().filename().string();
    if (set.name.empty()) set.name = "all";
    std::vector<AlignedFile> files;
    for (const auto& wav : wavs) {
      if (wav.stem().string().rfind(prefix, 0) != 0) continue;
      files.push_back(alignFile(session, wav, options.recognise));
      set.files.push_back(scoreFile(files.back(), files.back().outcome ? &*files.back().outcome : nullptr, schema,
                                    options.motion ? &session : nullptr));
      if (options.calibrationFolds == 0) files.back().outcome.reset();  // not needed again
      ++done;
      progress.update(double(done) / double(std::max<std::size_t>(1, todo)),
                      std::to_string(done) + "/" + std::to_string(todo) + " files");
    }
    if (set.files.empty()) continue;
    summarize(set);
    sets.push_back(std::move(set));
    if (options.calibrationFolds > 1) {
      sets.push_back(crossCalibrated(sets.back(), files, options.calibrationFolds, session.alignerName(), schema,
                                     options.motion ? &session : nullptr));
    }
  }
  progress.finish(std::to_string(done) + "/" + std::to_string(todo) + " files");
  if (sets.empty()) {
    throw InputError(options.command + ": no labelled recordings (NAME.wav/.flac/.ogg/.aiff + NAME.txt + NAME.words.tsv or "
                     "NAME.TextGrid) in " +
                     options.dataDir.string() +
                     (options.prefixes.empty() ? std::string() : " whose names start with " + core::joined(options.prefixes, " or ")));
  }
  return sets;
}

namespace {
/// The viseme agreement cell: "–" when no frame was scored (no phone labels).
std::string agreementCell(double agreement, std::size_t frames) {
  return frames ? core::fixedDecimals(100 * agreement, 1) + "%" : "–";
}
}  // namespace

std::string formatScores(const std::vector<SetScore>& sets, const std::string& aligner, bool perFile) {
  std::ostringstream os;
  os << "| set | aligner | files | words | missed | failed | mean ms | median ms | <=20 ms | <=50 ms "
        "| <=100 ms | worst file (mean ms) | viseme agreement | RTF |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : sets) {
    os << "| " << s.name << " | " << aligner << " | " << s.files.size() << " | " << s.labelWords << " | "
       << s.missed << " | " << s.failedFiles << " | " << core::fixedDecimals(s.meanMs, 1) << " | " << core::fixedDecimals(s.medianMs, 1)
       << " | " << core::fixedDecimals(100 * s.within20, 1) << "% | " << core::fixedDecimals(100 * s.within50, 1) << "% | "
       << core::fixedDecimals(100 * s.within100, 1) << "% | " << s.worstFile << " (" << core::fixedDecimals(s.worstFileMeanMs, 1)
       << ") | " << agreementCell(s.visemeAgreement, s.visemeFrames) << " | " << core::fixedDecimals(s.realTimeFactor, 4) << " |\n";
  }
  if (perFile) {
    os << "\n| file | words | matched | mean ms | median ms | viseme agreement | error |\n"
          "|---|---|---|---|---|---|---|\n";
    for (const auto& s : sets) {
      for (const auto& f : s.files) {
        os << "| " << f.name << " | " << f.labelWords << " | " << f.matched << " | " << core::fixedDecimals(f.meanMs(), 1)
           << " | " << core::fixedDecimals(median(f.errorsMs), 1) << " | " << agreementCell(f.visemeAgreement, f.visemeFrames) << " | "
           << f.error << " |\n";
      }
    }
  }
  return os.str();
}

std::string formatFlagScores(const std::vector<SetScore>& sets, const std::string& aligner) {
  std::ostringstream os;
  os << "| set | aligner | words | off > " << core::fixedDecimals(kFlagOffMs, 0)
     << " ms | flagged | flagged and off | precision | recall | files | script doubted |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  const auto share = [](std::size_t a, std::size_t b) {
    return b ? core::fixedDecimals(100.0 * double(a) / double(b), 1) + "%" : std::string("–");
  };
  for (const auto& s : sets) {
    std::size_t words = 0, off = 0, flagged = 0, both = 0, doubted = 0;
    for (const auto& f : s.files) {
      doubted += f.scriptDoubted;
      words += f.matched;
      off += f.offWords;
      flagged += f.flaggedWords;
      both += f.flaggedOffWords;
    }
    os << "| " << s.name << " | " << aligner << " | " << words << " | " << off << " | " << flagged << " | " << both
       << " | " << share(both, flagged) << " | " << share(both, off) << " | " << s.files.size() << " | " << doubted
       << " |\n";
  }
  return os.str();
}

std::string formatFlagEvidence(const std::vector<SetScore>& sets) {
  std::ostringstream os;
  os << "set\tfile\tword\toff\tflagged";
  for (const auto& n : timingEvidenceNames()) os << '\t' << n;
  os << '\n';
  for (const auto& s : sets) {
    for (const auto& f : s.files) {
      for (std::size_t i = 0; i < f.flagSamples.size(); ++i) {
        const auto& x = f.flagSamples[i];
        os << s.name << '\t' << f.name << '\t' << i << '\t' << x.off << '\t' << x.flagged;
        for (double v : x.evidence) os << '\t' << core::fixedDecimals(v, 4);
        os << '\n';
      }
    }
  }
  return os.str();
}

std::string formatMotionScores(const std::vector<SetScore>& sets, bool perFile) {
  std::vector<std::pair<std::string, core::MotionQc>> rows;
  for (const auto& s : sets) {
    if (s.motionFiles > 0) rows.emplace_back(s.name, s.motion);
  }
  std::string out = formatMotionTable(rows);
  if (perFile) {
    rows.clear();
    for (const auto& s : sets) {
      for (const auto& f : s.files) {
        if (f.motion) rows.emplace_back(f.name, *f.motion);
      }
    }
    out += "\n" + formatMotionTable(rows, "file");
  }
  return out;
}

bool isLabelSetFile(const std::filesystem::path& p) {
  if (isAudioExtension(p)) return true;
  const std::string name = p.filename().string();
  for (const std::string_view suffix : {".txt", ".words.tsv", ".phones.tsv", ".TextGrid"}) {
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) return true;
  }
  return false;
}

core::Calibration measureCalibration(const std::vector<SetScore>& sets, const std::string& aligner) {
  std::vector<core::BoundaryError> all;
  for (const auto& set : sets) {
    for (const auto& f : set.files) all.insert(all.end(), f.boundaries.begin(), f.boundaries.end());
  }
  if (all.empty()) {
    throw InputError("calibrate: no word of the labels matched an aligned word; check that the "
                     "labels (NAME.words.tsv) are of these recordings and scripts");
  }
  core::Calibration c = core::calibrate(all, aligner);
  const auto most = *std::max_element(c.boundaries.begin(), c.boundaries.end());
  if (most < core::kMinCalibrationBoundaries) {
    throw InputError("calibrate: only " + std::to_string(all.size()) +
                     " labelled boundaries matched, too few to measure an offset (at least " +
                     std::to_string(core::kMinCalibrationBoundaries) +
                     " of one kind); label more lines, a dozen sentences are enough");
  }
  // What the file could not hold (parseCalibration refuses it) is refused here, before writing.
  auto refuse = [](core::BoundaryKind kind, const std::string& cls, double sec, std::size_t n) {
    if (std::abs(sec) <= core::kMaxCalibrationOffsetSec) return;
    throw InputError("calibrate: the labels' " + std::string(core::toString(kind)) +
                     (cls.empty() ? "" : " " + cls) + " boundaries sit " +
                     core::fixedDecimals(1000.0 * std::abs(sec), 1) + " ms " + (sec < 0 ? "later" : "earlier") +
                     " than the aligned ones (median of " +
                     std::to_string(n) + "), beyond the ±" +
                     core::fixedDecimals(1000.0 * core::kMaxCalibrationOffsetSec, 0) +
                     " ms any labelling convention explains: the labels are shifted in time or are "
                     "not of these recordings; check them with speaku2 eval --data DIR --per-file");
  };
  for (std::size_t k = 0; k < core::kBoundaryKinds; ++k) {
    const auto kind = core::BoundaryKind(k);
    refuse(kind, "", c.offsetSec[k], c.boundaries[k]);
    for (const auto& [name, co] : c.classes[k]) refuse(kind, name, co.offsetSec, co.boundaries);
  }
  return c;
}

std::string formatCalibrationSummary(const std::vector<SetScore>& sets, const core::Calibration& c) {
  std::ostringstream os;
  for (std::size_t k = 0; k < core::kBoundaryKinds; ++k) {
    const auto kind = core::BoundaryKind(k);
    double before = 0.0, after = 0.0;
    std::size_t n = 0;
    for (const auto& set : sets) {
      for (const auto& f : set.files) {
        for (const auto& b : f.boundaries) {
          if (b.kind != kind) continue;
          before += std::abs(b.errorSec);
          after += std::abs(b.errorSec - c.offset(kind, b.phoneClass));
          ++n;
        }
      }
    }
    os << core::toString(kind) << ": ";
    if (n < core::kMinCalibrationBoundaries) {
      os << n << " boundaries, too few to measure: offset 0\n";
      continue;
    }
    os << "offset " << core::fixedDecimals(1000.0 * c.offset(kind), 1) << " ms over " << n << " boundaries ("
       << c.classes[k].size() << " phone-class refinements); mean error " << core::fixedDecimals(1000.0 * before / double(n), 1) << " -> about "
       << core::fixedDecimals(1000.0 * after / double(n), 1) << " ms\n";
  }
  std::size_t total = 0;
  for (const auto n : c.boundaries) total += n;
  if (total < core::kAdvisedCalibrationBoundaries) {
    os << "warning: measured on only " << total << " boundaries; offsets from fewer than about "
       << core::kAdvisedCalibrationBoundaries
       << " (five long sentences, ten short lines) can make other lines worse: label more lines and "
          "calibrate again\n";
  }
  return os.str();
}

}  // namespace speaku2::pipeline
