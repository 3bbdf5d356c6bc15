// The energy aligner: islands, a segmental dynamic programme over the script's phones and the
// frames (duration model + broad-class frame scores, optional pauses between words), then
// boundary refinement. See energy_aligner.hpp.
#include "speaku2/align/energy_aligner.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>

#include "align_input.hpp"
#include "duration_model.hpp"
#include "edge_refine.hpp"
#include "energy_pieces.hpp"
#include "frame_scores.hpp"
#include "snapping.hpp"
#include "speaku2/core/error.hpp"

namespace speaku2::align {
namespace {

using detail::BroadClass;

/// Plausible speaking rates relative to the duration table: a script needing more than
/// 1/kFastestRate times the speech there is, or less than 1/kSlowestRate, does not match.
constexpr double kFastestRate = 0.33;  // three times faster than the table's means
constexpr double kSlowestRate = 3.5;   // hesitant, slow spontaneous speech
/// Context analysed around a sub-range for the noise floor and the islands, seconds (the
/// segmenter's local floor window is 4 s).
constexpr double kFloorContextSec = 4.0;
/// Up to this many frames x phones one programme places the whole script (one byte of back
/// pointer per cell: 120 MB, about 5 min of read speech); beyond it the recording is aligned
/// piece by piece between long pauses (energy_pieces.hpp), in memory and time linear in length.
constexpr double kMaxDpCells = 1.2e8;
/// Longest and shortest piece the coarse word-to-piece programme of a long recording works on,
/// seconds; within these, sized as if two pieces were one programme of kMaxDpCells / 2 at the
/// script's mean phone density. With 60 s most pieces hold several sentences; with a first
/// design that checked each cut by the programme on the two pieces around it, 60 s was needed
/// (10-min mfa_cold_corpus3, mean ms: 15 s 4476, 30 s 8627, 45 s 2400, 60 s 292; now 290.6).
constexpr double kMaxPieceSec = 60.0;
constexpr double kMinPieceSec = 5.0;

std::string fmt(double v, int decimals = 2) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(decimals);
  os << v;
  return os.str();
}

struct Unit {            // one phone of the script, in order
  core::Phoneme phoneme;
  BroadClass cls;
  int word;
  bool wordFirst;
  bool wordLast;
  double meanSec;
  double sdSec;
};

/// Filled pauses ("uh", "um") are drawn out far beyond their phones' table durations: in
/// spontaneous speech they last about 200-600 ms (Shriberg 2001, "To 'errrr' is human"; the
/// mfa_ dev labels: 0.3-0.55 s). Their phones are stretched so the word's expected duration is
/// kFillerSec with a wide spread.
constexpr double kFillerSec = 0.35;
constexpr double kFillerLogSdFraction = 0.6;

/// Phrase-final lengthening of the last syllable (from its vowel on), as a factor on the table
/// means: Klatt 1976 (JASA 59, "Linguistic uses of segmental duration in English") reports
/// phrase-final syllables 30-60 % longer. Measured on dev + synth: x1.3 and x1.6 both help
/// (lj_ 40.1 -> 39.3 / 37.8 ms), x2.0 hurts mfa_; the whole word x1.3-1.6 helps less.
constexpr double kPhraseFinalLengthening = 1.6;

bool isFiller(std::string_view text) {
  std::string w;
  for (unsigned char c : text) {
    if (std::isalpha(c)) w.push_back(char(std::tolower(c)));
  }
  static constexpr std::string_view kFillers[] = {"uh", "um", "uhm", "er", "erm", "ah", "eh",
                                                  "hm", "hmm", "mm", "mhm", "uhh", "umm"};
  return std::find(std::begin(kFillers), std::end(kFillers), w) != std::end(kFillers);
}

std::vector<Unit> makeUnits(const AlignInput& input, const detail::DurationModel& model) {
  std::vector<Unit> units;
  for (std::size_t w = 0; w < input.words.size(); ++w) {
    const auto& pron = input.pronunciations[w];
    std::vector<core::Phoneme> phs;
    std::optional<std::size_t> stressed;  // index in phs of the stressed vowel (Italian)
    for (std::size_t i = 0; i < pron.slots.size(); ++i) {
      if (pron.stress == i) stressed = phs.size();
      if (!pron.slots[i].hold) phs.push_back(pron.slots[i].phoneme);
    }
    if (phs.empty()) phs.push_back(core::Phoneme::AX);  // a word we cannot pronounce: one schwa
    const bool filler = isFiller(input.words[w].text);
    double tableSec = 0.0;
    for (std::size_t k = 0; k < phs.size(); ++k) tableSec += model.of(phs[k], stressed == k).meanSec;
    // Phrase-final lengthening: the last vowel and what follows it, in the last word before
    // punctuation or the end of the script.
    const bool phraseFinal = w + 1 == input.words.size() || input.words[w + 1].pauseBefore;
    std::size_t lastVowel = 0;
    for (std::size_t k = 0; k < phs.size(); ++k) {
      if (detail::broadClassOf(phs[k]) == BroadClass::Vowel) lastVowel = k;
    }
    const double stretch = filler ? kFillerSec / tableSec : 1.0;
    for (std::size_t k = 0; k < phs.size(); ++k) {
      const auto d = model.of(phs[k], stressed == k);
      const bool lengthened = phraseFinal && !filler && k >= lastVowel;
      const double mean = d.meanSec * stretch * (lengthened ? kPhraseFinalLengthening : 1.0);
      const double sd = filler ? mean * kFillerLogSdFraction : d.sdSec;
      units.push_back({phs[k], detail::broadClassOf(phs[k]), int(w), k == 0, k + 1 == phs.size(),
                       mean, sd});
    }
  }
  return units;
}

// The naive baseline: words spread over the concatenated islands in proportion to their
// expected durations `expectedSec` (one per word); no acoustic evidence inside islands.
core::TimingChart naiveChart(const std::vector<core::ScriptWord>& words, const std::vector<double>& expected,
                             const std::vector<SpeechIsland>& islands, double speechSec) {
  const double expectedSec = std::accumulate(expected.begin(), expected.end(), 0.0);
  core::TimingChart chart;
  std::vector<double> cum(expected.size() + 1, 0.0);
  std::partial_sum(expected.begin(), expected.end(), cum.begin() + 1);
  auto speechToTime = [&](double s) {
    for (const auto& isl : islands) {
      if (s <= isl.durationSec()) return isl.startSec + s;
      s -= isl.durationSec();
    }
    return islands.back().endSec;
  };
  for (std::size_t w = 0; w < words.size(); ++w) {
    core::TimedWord tw;
    tw.text = words[w].text;
    const double a = cum[w] / expectedSec * speechSec;
    const double b = cum[w + 1] / expectedSec * speechSec;
    tw.startSec = speechToTime(a + 1e-9);
    tw.endSec = std::max(tw.startSec, speechToTime(b));
    tw.source = core::TimingSource::Energy;
    tw.confidence = 0.5;
    chart.words.push_back(tw);
  }
  return chart;
}

}  // namespace

EnergyAligner::EnergyAligner(EnergyAlignerOptions options) : options_(std::move(options)) {}

std::string EnergyAligner::name() const { return options_.naive ? "naive" : "energy"; }

core::TimingChart EnergyAligner::align(const AlignInput& input) const {
  const detail::CheckedInput checked = detail::checkAlignInput(input, "align");
  const std::string& src = checked.src;
  const double total = checked.durationSec, rs = checked.rangeStartSec, re = checked.rangeEndSec;
  const audio::Signal& sig = *input.signal;
  const std::string where = (rs > 0.0 || re < total) ? " between " + fmt(rs) + " and " + fmt(re) + " s" : "";
  if (re - rs < 0.05) {
    throw InputError("align: " + src + ": the range" + where + " is too short to hold speech");
  }
  audio::FeatureOptions featureOptions = options_.segmenter.features;
  featureOptions.compactVoicingFft = true;
  featureOptions.flux = false;  // read only near stops' bursts: fluxOfFrames() below
  const audio::Features feats = audio::analyze(sig, featureOptions, rs, re);
  // Islands come from the range widened by kFloorContextSec on both sides (clipped back to the
  // range): a short chunk that is nearly all speech has no pause to estimate the floor from.
  std::vector<SpeechIsland> islands;
  {
    const double ws = std::max(0.0, rs - kFloorContextSec);
    const double we = std::min(total, re + kFloorContextSec);
    const auto wide = (ws < rs || we > re)
                          ? findSpeechIslands(audio::analyze(sig, featureOptions, ws, we),
                                              options_.segmenter)
                          : findSpeechIslands(feats, options_.segmenter);
    for (auto isl : wide) {
      isl.startSec = std::max(isl.startSec, rs);
      isl.endSec = std::min(isl.endSec, re);
      if (isl.endSec - isl.startSec >= options_.segmenter.minSpeechMs / 1000.0) islands.push_back(isl);
    }
  }
  if (islands.empty()) {
    throw InputError("align: " + src + ": no speech found" + where + noSpeechReason(sig, rs, re));
  }
  const detail::DurationModel model(input.language);
  double speechSec = 0.0;
  for (const auto& isl : islands) speechSec += isl.durationSec();
  std::vector<double> expected(input.words.size());
  for (std::size_t w = 0; w < expected.size(); ++w) {
    expected[w] = isFiller(input.words[w].text) ? kFillerSec
                                                 : model.expectedWordSec(input.pronunciations[w]);
  }
  const double expectedSec = std::accumulate(expected.begin(), expected.end(), 0.0);
  const double n = double(input.words.size());
  if (speechSec < expectedSec * kFastestRate) {
    const double fit = std::floor(speechSec / (expectedSec / n * kFastestRate));
    const int missing = int(n - std::max(0.0, fit));
    throw InputError("align: " + src + ": the script is much longer than the speech" + where +
                     ": its " + std::to_string(input.words.size()) + " words need about " +
                     fmt(expectedSec, 1) + " s but there are only " + fmt(speechSec, 1) +
                     " s of speech; about " + std::to_string(missing) +
                     " words could not be placed; check that the script matches the recording");
  }
  if (speechSec > expectedSec * kSlowestRate) {
    const int extra = int(std::round(speechSec / (expectedSec / n * kSlowestRate) - n));
    throw InputError("align: " + src + ": the script is much shorter than the speech" + where +
                     ": its " + std::to_string(input.words.size()) + " words need about " +
                     fmt(expectedSec, 1) + " s but there are " + fmt(speechSec, 1) +
                     " s of speech; about " + std::to_string(std::max(1, extra)) +
                     " spoken words have no script word; check that the script is complete");
  }

  if (options_.naive) return naiveChart(input.words, expected, islands, speechSec);

  core::TimingChart chart;

  const std::vector<Unit> units = makeUnits(input, model);
  const double rate = std::clamp(speechSec / expectedSec, 0.5, 2.0);
  detail::FrameScores scores(feats, islands);
  std::vector<detail::DpUnit> dpUnits;
  dpUnits.reserve(units.size());
  for (const auto& u : units) {
    const bool pauseOk = u.wordFirst && input.words[std::size_t(u.word)].pauseBefore;
    dpUnits.push_back({int(u.cls), u.meanSec * rate, u.sdSec * rate, u.wordFirst, u.wordLast, pauseOk});
  }
  detail::DpResult path;
  const double density = double(units.size()) / double(feats.size());  // phones per frame
  if (double(feats.size()) * double(units.size()) <= kMaxDpCells) {
    path = detail::segmentalAlign(scores, dpUnits, feats.hopSec);
  } else {
    // A long recording: a coarse assignment of words to pieces between long pauses, then the
    // same programme in a band around it.
    const double pieceFrames = std::sqrt(kMaxDpCells / 2.0 / density) / 2.0;
    const double pieceSec = std::clamp(pieceFrames * feats.hopSec, kMinPieceSec, kMaxPieceSec);
    detail::PieceScript ps;
    ps.units = std::move(dpUnits);
    ps.expectedWordSec = expected;
    ps.firstUnit.assign(input.words.size() + 1, int(units.size()));
    for (std::size_t j = units.size(); j-- > 0;) ps.firstUnit[std::size_t(units[j].word)] = int(j);
    for (const auto& w : input.words) ps.pauseBefore.push_back(w.pauseBefore);
    path = detail::segmentalAlignInPieces(scores, feats, islands, ps, pieceSec, src);
  }

  // Phones and words from the path (boundaries as times in the signal).
  auto frameTime = [&](int b) {
    return std::clamp(feats.startSec + double(b) * feats.hopSec + feats.frameSec / 2 - feats.hopSec / 2, rs, re);
  };
  chart.words.resize(input.words.size());
  for (std::size_t w = 0; w < input.words.size(); ++w) {
    chart.words[w].text = input.words[w].text;
    chart.words[w].source = core::TimingSource::Energy;
  }
  std::vector<double> wordConfSum(input.words.size(), 0.0);
  std::vector<int> wordConfN(input.words.size(), 0);
  for (std::size_t j = 0; j < units.size(); ++j) {
    const auto& seg = path.segments[j];
    core::TimedPhone ph;
    ph.phone = std::string(core::toArpabet(units[j].phoneme));
    ph.startSec = frameTime(seg.startFrame);
    ph.endSec = frameTime(seg.endFrame);
    ph.wordIndex = units[j].word;
    ph.confidence = seg.confidence;
    chart.phones.push_back(ph);
    auto& tw = chart.words[std::size_t(units[j].word)];
    if (units[j].wordFirst) tw.startSec = ph.startSec;
    if (units[j].wordLast) tw.endSec = ph.endSec;
    wordConfSum[std::size_t(units[j].word)] += seg.confidence;
    wordConfN[std::size_t(units[j].word)] += 1;
  }
  for (std::size_t w = 0; w < chart.words.size(); ++w) {
    chart.words[w].confidence = std::clamp(wordConfSum[w] / std::max(1, wordConfN[w]), 0.0, 1.0);
  }
  if (options_.refine) {
    std::vector<bool> startsWithStop(input.words.size(), false);
    for (const auto& u : units) {
      if (u.wordFirst) startsWithStop[std::size_t(u.word)] = detail::isStop(u.phoneme);
    }
    detail::refineBoundaries(chart, startsWithStop, feats, [&](const std::vector<std::size_t>& frames) {
      return audio::fluxOfFrames(sig, featureOptions, frames, rs, re);
    });
  }
  if (options_.refineEdges) {
    // Edges next to silence on a 2 ms hop (docs/energy-aligner.md, Edges next to silence).
    const auto& rules = detail::defaultEdgeRules();
    const std::vector<bool> movable(chart.words.size(), true);
    detail::refineSilenceEdges(detail::EdgeTracks::of(sig, rules), rules, chart.words, chart.phones, movable);
    for (auto& w : chart.words) {
      w.startSec = std::clamp(w.startSec, rs, re);
      w.endSec = std::clamp(w.endSec, w.startSec, re);
    }
    detail::fitPhonesToWords(chart.words, chart.phones, movable);
  }
  return chart;
}

}  // namespace speaku2::align
