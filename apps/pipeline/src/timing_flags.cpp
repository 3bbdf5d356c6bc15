// The calibrated "check this word" flag (timing_flags.hpp, docs/accuracy.md, Flags).
#include "speaku2/pipeline/timing_flags.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

#include "speaku2/core/calibration.hpp"
#include "speaku2/core/data.hpp"
#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::pipeline {
namespace {

/// A gap between two words at least this long is a pause, s (a word at the take's start or
/// end counts as next to one).
constexpr double kPauseSec = 0.1;
/// Levels just inside and outside a word's edges are measured over this much audio, s.
constexpr double kEdgeWindowSec = 0.05;
/// A phone this short is at the acoustic model's minimum (3 frames of 10 ms, plus rounding).
constexpr double kMinimumPhoneSec = 0.0405;
/// Level differences enter the score in units of this many dB, clamped to kLevelClamp units
/// either way (a window of digital silence would otherwise weigh without bound).
constexpr double kLevelUnitDb = 10.0;
constexpr double kLevelClamp = 4.0;
/// The take's floor level is this percentile of its kEdgeWindowSec windows' levels.
constexpr double kFloorPercentile = 10.0;
/// A word shorter than this, s, is short (most are a function word squeezed between two).
constexpr double kShortWordSec = 0.1;
/// The aligner's posterior spread of an edge enters the score as ln(1 + sd / this), s: one
/// 10 ms frame of doubt counts about as much as the next ten.
constexpr double kSpreadUnitSec = 0.01;

enum Evidence : std::size_t {
  kAlignerMark,     // the aligner marked it "may not match" (0/1)
  kLowConfidence,   // 1 - the word's confidence
  kLowPhone,        // 1 - its lowest phone confidence (0 without phones)
  kNotAcoustic,     // placed by the energy aligner or the acoustic aligner's fallback (0/1)
  kPace,            // ln(the word's seconds per phone / the take's median), 0 without phones
  kPaceAbs,         // |kPace|
  kShortPhones,     // share of its phones at the model's minimum length
  kPauseBefore,     // a pause (or the take's start) before it (0/1)
  kPauseAfter,      // a pause (or the take's end) after it (0/1)
  kStopAfterPause,  // starts with a stop after a pause (0/1)
  kWeakEndAtPause,  // ends in a stop, fricative or nasal before a pause (0/1)
  kOutsideStart,    // level just before its start - its own level, kLevelUnitDb units
  kInsideStart,     // level of its first kEdgeWindowSec - its own level
  kInsideEnd,       // level of its last kEdgeWindowSec - its own level
  kOutsideEnd,      // level just after its end - its own level
  kShortWord,       // shorter than kShortWordSec (0/1)
  kPrevLowPhone,    // kLowPhone of the word before (0 for the first)
  kNextLowPhone,    // kLowPhone of the word after (0 for the last)
  kGapBefore,       // ln(1 + the gap before it / kPauseSec) (the take's start counts as no gap)
  kGapAfter,        // ln(1 + the gap after it / kPauseSec)
  kOutsideStartFloor,  // after a pause: level just before its start - the take's floor, units
  kInsideStartFloor,   // after a pause: level of its first window - the take's floor
  kInsideEndFloor,     // before a pause: level of its last window - the take's floor
  kOutsideEndFloor,    // before a pause: level just after its end - the take's floor
  kStartSpread,     // ln(1 + the start's posterior standard deviation / kSpreadUnitSec), 0 unknown
  kEndSpread,       // the same for its end
  kSpread,          // the larger of the two
  kEvidenceCount,
};

const std::string& edgeClass(const core::TimingChart& chart, const std::vector<std::vector<std::size_t>>& phonesOf,
                             std::size_t w, bool start) {
  static const std::string kNone;
  const auto& ps = phonesOf[w];
  if (ps.empty()) return kNone;
  return core::phoneClass(chart.phones[start ? ps.front() : ps.back()].phone);
}

double levelUnits(double db, double reference) {
  return std::clamp((db - reference) / kLevelUnitDb, -kLevelClamp, kLevelClamp);
}

std::string lineError(const std::string& source, std::size_t lineNo, const std::string& what) {
  return "flags: " + source + " line " + std::to_string(lineNo) + ": " + what;
}

double number(const std::string& s, const std::string& source, std::size_t lineNo) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(s, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (s.empty() || used != s.size() || !std::isfinite(v)) {
    throw InputError(lineError(source, lineNo, "'" + s + "' is not a number"));
  }
  return v;
}

}  // namespace

const std::vector<std::string>& timingEvidenceNames() {
  static const std::vector<std::string> kNames = {
      "aligner_mark",   "low_confidence", "low_phone",   "not_acoustic", "pace",        "pace_abs",
      "short_phones",   "pause_before",   "pause_after", "stop_after_pause", "weak_end_at_pause",
      "outside_start",  "inside_start",   "inside_end",  "outside_end", "short_word",
      "prev_low_phone", "next_low_phone", "gap_before",  "gap_after",
      "outside_start_floor", "inside_start_floor", "inside_end_floor", "outside_end_floor",
      "start_spread",   "end_spread",     "spread"};
  return kNames;
}

std::vector<std::vector<double>> timingEvidence(const core::TimingChart& chart, const std::vector<bool>& aligned,
                                                const audio::Signal& signal, std::vector<double>* phoneLevelsDb) {
  const auto& words = chart.words;
  const std::size_t n = words.size();
  std::vector<std::vector<std::size_t>> phonesOf(n);
  for (std::size_t p = 0; p < chart.phones.size(); ++p) {
    const int w = chart.phones[p].wordIndex;
    if (w >= 0 && std::size_t(w) < n) phonesOf[std::size_t(w)].push_back(p);
  }
  for (auto& ps : phonesOf) {
    std::sort(ps.begin(), ps.end(), [&](std::size_t a, std::size_t b) { return chart.phones[a].startSec < chart.phones[b].startSec; });
  }
  // The take's pace: the median seconds per phone over its words with phones.
  std::vector<double> perPhone;
  for (std::size_t i = 0; i < n; ++i) {
    if (!phonesOf[i].empty()) perPhone.push_back((words[i].endSec - words[i].startSec) / double(phonesOf[i].size()));
  }
  double pace = 0.0;
  if (!perPhone.empty()) {
    std::nth_element(perPhone.begin(), perPhone.begin() + std::ptrdiff_t(perPhone.size() / 2), perPhone.end());
    pace = perPhone[perPhone.size() / 2];
  }
  // Levels: the word, and kEdgeWindowSec outside and inside each edge.
  std::vector<audio::TimeSpan> spans;
  spans.reserve(5 * n);
  for (const auto& w : words) {
    spans.push_back({w.startSec, w.endSec});
    spans.push_back({w.startSec - kEdgeWindowSec, w.startSec});
    spans.push_back({w.startSec, std::min(w.endSec, w.startSec + kEdgeWindowSec)});
    spans.push_back({std::max(w.startSec, w.endSec - kEdgeWindowSec), w.endSec});
    spans.push_back({w.endSec, w.endSec + kEdgeWindowSec});
  }
  // The take's floor: the kFloorPercentile-th percentile of its kEdgeWindowSec levels. All the
  // levels from one pass of spanLevelsDb's filter: the words', the floor's, the phones'.
  const std::size_t wordSpans = spans.size();
  if (n > 0) {
    for (double t = 0.0; t + kEdgeWindowSec <= signal.durationSec(); t += kEdgeWindowSec) spans.push_back({t, t + kEdgeWindowSec});
  }
  const std::size_t floorSpans = spans.size();
  if (phoneLevelsDb) {
    for (const auto& p : chart.phones) spans.push_back({p.startSec, p.endSec});
  }
  std::vector<double> level = spans.empty() ? std::vector<double>{} : audio::spanLevelsDb(signal, spans);
  if (phoneLevelsDb) phoneLevelsDb->assign(level.begin() + std::ptrdiff_t(floorSpans), level.end());
  double floorDb = -120.0;
  if (n > 0) {
    std::vector<double> fl(level.begin() + std::ptrdiff_t(wordSpans), level.begin() + std::ptrdiff_t(floorSpans));
    if (!fl.empty()) {
      const auto k = std::size_t(double(fl.size() - 1) * kFloorPercentile / 100.0);
      std::nth_element(fl.begin(), fl.begin() + std::ptrdiff_t(k), fl.end());
      floorDb = fl[k];
    }
  }
  level.resize(wordSpans);
  std::vector<std::vector<double>> rows(n, std::vector<double>(kEvidenceCount, 0.0));
  for (std::size_t i = 0; i < n; ++i) {
    const auto& w = words[i];
    auto& r = rows[i];
    r[kAlignerMark] = i < aligned.size() && aligned[i] ? 1.0 : 0.0;
    r[kLowConfidence] = 1.0 - std::clamp(w.confidence, 0.0, 1.0);
    r[kNotAcoustic] = w.source == core::TimingSource::Energy || w.source == core::TimingSource::Fallback ? 1.0 : 0.0;
    const double sec = w.endSec - w.startSec;
    if (!phonesOf[i].empty()) {
      double lowest = 1.0;
      std::size_t shortPhones = 0;
      for (std::size_t p : phonesOf[i]) {
        const auto& ph = chart.phones[p];
        lowest = std::min(lowest, ph.confidence);
        shortPhones += ph.endSec - ph.startSec <= kMinimumPhoneSec;
      }
      r[kLowPhone] = 1.0 - std::clamp(lowest, 0.0, 1.0);
      r[kShortPhones] = double(shortPhones) / double(phonesOf[i].size());
      if (pace > 0.0 && sec > 0.0) {
        r[kPace] = std::log(sec / double(phonesOf[i].size()) / pace);
        r[kPaceAbs] = std::abs(r[kPace]);
      }
    }
    const bool pauseBefore = i == 0 || w.startSec - words[i - 1].endSec >= kPauseSec;
    const bool pauseAfter = i + 1 == n || words[i + 1].startSec - w.endSec >= kPauseSec;
    r[kPauseBefore] = pauseBefore;
    r[kPauseAfter] = pauseAfter;
    r[kStopAfterPause] = pauseBefore && edgeClass(chart, phonesOf, i, true) == "stop";
    const std::string& last = edgeClass(chart, phonesOf, i, false);
    r[kWeakEndAtPause] = pauseAfter && (last == "stop" || last == "fricative" || last == "nasal");
    const double own = level[5 * i];
    r[kOutsideStart] = levelUnits(level[5 * i + 1], own);
    r[kInsideStart] = levelUnits(level[5 * i + 2], own);
    r[kInsideEnd] = levelUnits(level[5 * i + 3], own);
    r[kOutsideEnd] = levelUnits(level[5 * i + 4], own);
    r[kShortWord] = sec < kShortWordSec ? 1.0 : 0.0;
    const double gapBefore = i == 0 ? 0.0 : std::max(0.0, w.startSec - words[i - 1].endSec);
    const double gapAfter = i + 1 == n ? 0.0 : std::max(0.0, words[i + 1].startSec - w.endSec);
    r[kGapBefore] = std::log1p(gapBefore / kPauseSec);
    r[kGapAfter] = std::log1p(gapAfter / kPauseSec);
    r[kStartSpread] = std::log1p(std::max(0.0, w.startSdSec) / kSpreadUnitSec);
    r[kEndSpread] = std::log1p(std::max(0.0, w.endSdSec) / kSpreadUnitSec);
    r[kSpread] = std::max(r[kStartSpread], r[kEndSpread]);
    if (pauseBefore) {
      r[kOutsideStartFloor] = levelUnits(level[5 * i + 1], floorDb);
      r[kInsideStartFloor] = levelUnits(level[5 * i + 2], floorDb);
    }
    if (pauseAfter) {
      r[kInsideEndFloor] = levelUnits(level[5 * i + 3], floorDb);
      r[kOutsideEndFloor] = levelUnits(level[5 * i + 4], floorDb);
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) rows[i][kPrevLowPhone] = rows[i - 1][kLowPhone];
    if (i + 1 < n) rows[i][kNextLowPhone] = rows[i + 1][kLowPhone];
  }
  return rows;
}

double TimingFlagRule::score(const std::vector<double>& evidence) const {
  double z = bias;
  for (std::size_t k = 0; k < weights.size() && k < evidence.size(); ++k) z += weights[k] * evidence[k];
  return 1.0 / (1.0 + std::exp(-z));
}

TimingFlagRule parseTimingFlagRule(std::string_view text, const std::string& source) {
  const auto& names = timingEvidenceNames();
  TimingFlagRule rule;
  rule.weights.assign(names.size(), 0.0);
  std::vector<bool> seen(names.size(), false);
  bool haveBias = false, haveThreshold = false;
  for (const core::TextLine& numbered : core::splitLines(text)) {
    // Not a structured binding: clang 14 (the fuzz build) cannot capture one in a lambda.
    const std::size_t lineNo = numbered.number;
    const std::string_view line = numbered.text;
    if (line.empty() || line.front() == '#') continue;
    const auto f = core::splitTabs(line);
    if ((f[0] == "bias" || f[0] == "threshold") && f.size() == 2) {
      const double v = number(f[1], source, lineNo);
      if (f[0] == "bias") {
        rule.bias = v;
        haveBias = true;
      } else {
        if (!(v > 0.0 && v < 1.0)) throw InputError(lineError(source, lineNo, "threshold " + f[1] + " is not in (0, 1)"));
        rule.threshold = v;
        haveThreshold = true;
      }
      continue;
    }
    if (f[0] != "weight" || f.size() != 3) {
      throw InputError(lineError(source, lineNo, "expected bias<TAB>VALUE, threshold<TAB>VALUE or weight<TAB>NAME<TAB>VALUE"));
    }
    const auto it = std::find(names.begin(), names.end(), f[1]);
    if (it == names.end()) {
      throw InputError(lineError(source, lineNo, "unknown evidence '" + f[1] + "' (known: " + core::joined(names, ", ") + ")"));
    }
    const auto k = std::size_t(it - names.begin());
    rule.weights[k] = number(f[2], source, lineNo);
    seen[k] = true;
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (!seen[k]) throw InputError("flags: " + source + ": no weight for '" + names[k] + "'; give one (0 to ignore it)");
  }
  if (!haveBias || !haveThreshold) {
    throw InputError("flags: " + source + ": needs a bias line and a threshold line");
  }
  return rule;
}

const TimingFlagRule& defaultTimingFlagRule() {
  static const TimingFlagRule kRule = [] {
    const auto text = core::embeddedData("flags/timing.tsv");
    if (!text) throw Error("flags: the embedded flags/timing.tsv is missing from the build");
    return parseTimingFlagRule(*text, "flags/timing.tsv");
  }();
  return kRule;
}

void applyTimingFlags(core::TimingChart& chart, const std::vector<std::vector<double>>& evidence,
                      const TimingFlagRule& rule) {
  for (std::size_t i = 0; i < chart.words.size(); ++i) {
    auto& w = chart.words[i];
    const bool userTimed = w.source == core::TimingSource::Locked || w.source == core::TimingSource::Manual;
    w.flagged = !userTimed && i < evidence.size() && rule.score(evidence[i]) >= rule.threshold;
  }
}

}  // namespace speaku2::pipeline
