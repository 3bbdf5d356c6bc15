// The phones of a chunk of the acoustic aligner (acoustic_run.hpp): a state-level alignment of
// the chosen pronunciations on the scores the accepted word path's decoder computed
// (phone_viterbi.hpp), with that decoder's -silprob for silence between words and each word
// kept within kPhoneBandSec of the word pass's. Where that finds no path (or there are no
// scores: a fallback chunk, phonesFromWordScores off), a phone decode of its own.
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "acoustic_run.hpp"
#include "phone_viterbi.hpp"

namespace speaku2::align::detail {
namespace {

/// Pause edges from the phone pass: a word start (end) with at least this much of the phone
/// path's silence before (after) it, or at the edge of the phone pass, takes the phone path's
/// time (see the phone pass below), s.
constexpr double kPhonePauseSec = 0.03;
/// The phone alignment keeps each word's phones within this much of the word pass's word,
/// seconds: outside the word pass's path the decoder scored few senones (mfa_ 43.2 ms with no
/// band, 40.7 with 0.1 s, 40.1 with 0.05 s; the other sets the same).
constexpr double kPhoneBandSec = 0.05;

/// The phone pass's optional words between words: silence and noise (the en-us model's SIL
/// and +NSN+; its +SPN+ "speech noise" made mfa_ worse, 45 -> 67 ms).
constexpr std::pair<const char*, const char*> kGapWords[] = {{"gsil", "SIL"}, {"gnoise", "+NSN+"}};
bool isGapWord(const std::string& w) {
  for (const auto& [name, phone] : kGapWords)
    if (w == name) return true;
  return false;
}
/// Phone confidence of phones spread inside a word when the phone pass did not match.
constexpr double kSpreadPhoneConfidence = 0.2;

/// The phones of the chosen pronunciations of the placed words, in order.
void choosePhones(const AlignRun& run, std::size_t next, const std::vector<DecodedWord>& got, PhonePath& path) {
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto& pw = run.plan[next + got[k].offset];
    const auto* pr = &pw.prons[std::size_t(got[k].variant) < pw.prons.size() ? std::size_t(got[k].variant) : 0];
    // A hesitation the decoder took as spoken noise keeps its word times; its phones
    // (the visemes) are the written pronunciation's, aligned inside them.
    if (isSpokenNoise(*pr)) pr = &pw.prons[0];
    path.prons.push_back(pr);
    for (const auto& ph : *pr) path.seq.emplace_back(next + got[k].offset, ph);
  }
}

/// State-level alignment on the scores the word pass computed for these frames (no second
/// scoring); the span starts on the chunk's frame grid. Leaves path.phs empty when it finds no
/// path.
void phonesOnScores(AlignRun& run, const TimeSpan& ch, std::size_t next, const std::vector<DecodedWord>& got,
                    const PsScores& scores, PhonePath& path) {
  const AcousticOptions& options = run.options;
  const int f0 = std::clamp(int(std::floor((path.p0 - ch.startSec) / kPsFrameSec)), 0, scores.frames - 1);
  const int f1 = std::clamp(int(std::ceil((path.p1 - ch.startSec) / kPsFrameSec)), f0 + 1, scores.frames);
  const auto& model = run.impl.model(options.modelDir);
  std::vector<std::vector<int>> ids;
  for (const auto* pr : path.prons) {
    ids.emplace_back();
    for (const auto& ph : *pr) ids.back().push_back(model.ciPhone(ph));
  }
  ViterbiOptions vo;
  vo.gapEnterLn = std::log(scores.silprob);
  if (options.posteriorWeight > 0) vo.posteriorScale = options.posteriorScale;
  const double base = ch.startSec + f0 * kPsFrameSec;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto& w = run.chart.words[next + got[k].offset];
    vo.wordFrames.emplace_back(int(std::floor((w.startSec - kPhoneBandSec - base) / kPsFrameSec)),
                               int(std::ceil((w.endSec + kPhoneBandSec - base) / kPsFrameSec)));
  }
  const auto aligned = alignPhones(model, scores, f0, f1 - f0, ids, vo);
  if (aligned.empty()) return;
  path.p0 = ch.startSec + f0 * kPsFrameSec;
  for (std::size_t q = 0; q < aligned.size(); ++q) {
    PsSegment seg;
    seg.word = path.seq[q].second;
    seg.startFrame = aligned[q].startFrame;
    seg.endFrame = aligned[q].endFrame;
    seg.acousticLn = aligned[q].acousticLn;
    path.phs.push_back(std::move(seg));
    if (aligned[q].posterior) {  // else the chunk keeps its Viterbi boundaries
      path.meanSec.emplace_back(path.p0 + aligned[q].meanStart * kPsFrameSec + options.boundaryOffsetSec,
                                path.p0 + aligned[q].meanEnd * kPsFrameSec + options.boundaryOffsetSec);
      path.sdSec.emplace_back(aligned[q].sdStart * kPsFrameSec, aligned[q].sdEnd * kPsFrameSec);
    }
  }
}

/// A phone decode of its own: single-phone "words" in the order of the chosen
/// pronunciations, with optional silence and noise (kGapWords, repeatable) between
/// words and at both ends instead of the decoder's filler loops, which would also
/// allow a pause between the phones of a word. (PocketSphinx's grammar search scores
/// a one-phone word as if silence followed it, so its boundaries inside words are
/// worse than the alignment on the scores; narrow beams here drifted up to 300 ms on
/// LJ001-0001.)
void decodePhones(AlignRun& run, const std::vector<float>* prior, PhonePath& path) {
  ++run.impl.stats.phoneDecodes;
  auto& phoneDec = run.impl.phoneDecoder(run.options);
  std::string gap = " (";
  for (const auto& [name, phone] : kGapWords) {
    phoneDec.addWord(name, {phone});
    gap += std::string(gap.size() > 2 ? " | " : "") + name;
  }
  gap += ")*";
  std::string g = "#JSGF V1.0;\ngrammar phones;\npublic <utt> =" + gap;
  for (std::size_t k = 0; k < path.prons.size(); ++k) {
    if (k > 0) g += gap;
    for (const auto& ph : *path.prons[k]) {
      phoneDec.addWord("p" + ph, {ph});
      g += " p" + ph;
    }
  }
  g += gap + ";\n";
  for (const auto& seg : phoneDec.decode(g, toPcm(run.signal, path.p0, path.p1), prior))
    if (!seg.filler() && !isGapWord(seg.word)) path.phs.push_back(seg);
}

bool haveMeans(const AlignRun& run, const PhonePath& path) {
  return path.ok() && path.meanSec.size() == path.seq.size() && path.sdSec.size() == path.seq.size() &&
         run.options.posteriorWeight > 0;
}

/// Blends a Viterbi boundary toward its posterior mean (AcousticOptions::posteriorWeight).
double toMean(const AlignRun& run, double viterbi, double mean) {
  return viterbi + run.options.posteriorWeight * (mean - viterbi);
}

}  // namespace

PhonePath phonePath(AlignRun& run, const TimeSpan& ch, const std::vector<float>* prior,
                    std::size_t next, const std::vector<DecodedWord>& got, const PsScores& scores) {
  PhonePath path;
  choosePhones(run, next, got, path);
  path.p0 = std::max(ch.startSec, run.chart.words[next].startSec - 0.2);
  path.p1 = std::min(ch.endSec, run.chart.words[next + got.back().offset].endSec + 0.2);
  if (!scores.empty()) phonesOnScores(run, ch, next, got, scores, path);
  if (path.phs.empty()) decodePhones(run, prior, path);
  return path;
}

void moveWordEdges(AlignRun& run, const TimeSpan& ch, std::size_t next,
                   const std::vector<DecodedWord>& got, const PhonePath& path) {
  const AcousticOptions& options = run.options;
  auto& words = run.chart.words;
  const auto& seq = path.seq;
  const auto& phs = path.phs;
  const bool means = haveMeans(run, path);
  // Each word's span on the phone path, and whether a pause of it lies on either side.
  std::vector<double> ps(got.size()), pe(got.size());
  std::vector<std::size_t> firstPhone(got.size()), lastPhone(got.size());
  for (std::size_t k = 0, q = 0; k < got.size(); ++k) {
    const auto wi = next + got[k].offset;
    firstPhone[k] = q;
    while (q < seq.size() && seq[q].first == wi) ++q;
    lastPhone[k] = q - 1;
    ps[k] = path.p0 + phs[firstPhone[k]].startFrame * kPsFrameSec + options.boundaryOffsetSec;
    pe[k] = path.p0 + (phs[q - 1].endFrame + 1) * kPsFrameSec + options.boundaryOffsetSec;
  }
  auto pauseBefore = [&](std::size_t k) { return k == 0 || ps[k] - pe[k - 1] >= kPhonePauseSec; };
  auto movable = [&](std::size_t k) {
    const auto wi = next + got[k].offset;
    return words[wi].source != core::TimingSource::Locked && !run.flags.asSpokenNoise[wi];
  };
  if (options.edgesFromPhonePass) {
    // Pause edges from the phone path: next to a pause the word pass's filler loops
    // tend to stretch a word over part of the silence. Measured in
    // docs/acoustic-aligner.md (phone alignment on the word pass's scores: mfa_ 41.7 ->
    // 40.1 ms, synth 14.6 -> 14.3, lj_ and praatio_ the same; inner boundaries stay the
    // word pass's). A hesitation decoded as spoken noise keeps the word pass's edges:
    // its written phones do not fit it (that is why it was spoken noise).
    for (std::size_t k = 0; k < got.size(); ++k) {
      if (!movable(k)) continue;
      auto& w = words[next + got[k].offset];
      if (pauseBefore(k)) w.startSec = std::clamp(ps[k], ch.startSec, ch.endSec);
      if (k + 1 == got.size() || pauseBefore(k + 1)) w.endSec = std::clamp(pe[k], ch.startSec, ch.endSec);
      w.endSec = std::max(w.endSec, w.startSec);
    }
  }
  if (means) {
    for (std::size_t k = 0; k < got.size(); ++k) {  // evidence for the timing flags
      auto& w = words[next + got[k].offset];
      w.startSdSec = path.sdSec[firstPhone[k]].first;
      w.endSdSec = path.sdSec[lastPhone[k]].second;
    }
    // Inner boundaries (no pause between the words) toward their posterior mean: the
    // word pass's boundary and the mean of the end of one word and the start of the next
    // (equal unless the posterior sees some chance of a pause between them).
    for (std::size_t k = 1; k < got.size(); ++k) {
      if (pauseBefore(k) || !movable(k - 1) || !movable(k)) continue;
      auto& a = words[next + got[k - 1].offset];
      auto& b = words[next + got[k].offset];
      const double mean = 0.5 * (path.meanSec[lastPhone[k - 1]].second + path.meanSec[firstPhone[k]].first);
      const double at = toMean(run, 0.5 * (a.endSec + b.startSec), mean);
      a.endSec = b.startSec = std::clamp(at, a.startSec, b.endSec);
    }
  }
  for (std::size_t k = 1; k < got.size(); ++k) {  // one edge moved, the other not
    auto& a = words[next + got[k - 1].offset];
    auto& b = words[next + got[k].offset];
    if (b.startSec >= a.endSec) continue;
    b.startSec = a.endSec = std::clamp(0.5 * (a.endSec + b.startSec), a.startSec, b.endSec);
  }
}

void addPhones(AlignRun& run, std::size_t next, const std::vector<DecodedWord>& got, const PhonePath& path) {
  const AcousticOptions& options = run.options;
  const auto& seq = path.seq;
  const auto& phs = path.phs;
  const bool phonesOk = path.ok();
  const bool means = haveMeans(run, path);
  std::size_t j = 0;
  for (std::size_t k = 0; k < got.size(); ++k) {
    const auto wi = next + got[k].offset;
    const auto& w = run.chart.words[wi];
    std::vector<core::TimedPhone> wp;
    for (; j < seq.size() && seq[j].first == wi; ++j) {
      core::TimedPhone p;
      p.phone = seq[j].second;
      p.wordIndex = int(wi);
      if (phonesOk) {
        p.startSec = path.p0 + phs[j].startFrame * kPsFrameSec + options.boundaryOffsetSec;
        p.endSec = path.p0 + (phs[j].endFrame + 1) * kPsFrameSec + options.boundaryOffsetSec;
        if (means) p.endSec = toMean(run, p.endSec, path.meanSec[j].second);
        p.confidence = confidenceFromScore(phs[j].acousticLn, phs[j].endFrame - phs[j].startFrame + 1);
      } else {
        p.confidence = kSpreadPhoneConfidence;
      }
      wp.push_back(p);
    }
    // Phones stay inside their word: first starts at the word start, last ends at its
    // end, inner boundaries clamped and monotonic (or spread evenly without a phone pass).
    const double ws = w.startSec, we = w.endSec;
    for (std::size_t q = 0; q < wp.size(); ++q) {
      if (!phonesOk) {
        wp[q].startSec = ws + (we - ws) * double(q) / double(wp.size());
        wp[q].endSec = ws + (we - ws) * double(q + 1) / double(wp.size());
        continue;
      }
      const double lo = q == 0 ? ws : wp[q - 1].endSec;
      wp[q].startSec = lo;
      wp[q].endSec = q + 1 == wp.size() ? we : std::clamp(wp[q].endSec, lo, we);
    }
    run.chart.phones.insert(run.chart.phones.end(), wp.begin(), wp.end());
  }
}

void alignChunkPhones(AlignRun& run, const TimeSpan& ch, const std::vector<float>* prior,
                      std::size_t next, const std::vector<DecodedWord>& got, const PsScores& scores) {
  const PhonePath path = phonePath(run, ch, prior, next, got, scores);
  if (path.ok()) moveWordEdges(run, ch, next, got, path);
  addPhones(run, next, got, path);
}

}  // namespace speaku2::align::detail
