#include "speaku2/align/constrained.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "speaku2/core/error.hpp"
#include "speaku2/core/text.hpp"

namespace speaku2::align {
namespace {

// Locks read from a chart carry the rounding of its text format (TSV: 1 ms); two locks that
// touch may overlap by that much.
constexpr double kTouchToleranceSec = 0.0005;
// A re-aligned word that starts this close after a locked word's end (or ends this close before
// the next lock's start) touches it: the acoustic decoder puts a boundary on its first frame
// 7.8 ms in (AcousticOptions::boundaryOffsetSec), which left a gap between the lock and a word
// already under way when the span began, a sliver of silence in Praat and in the keys.
constexpr double kLockSnapSec = 0.012;

std::string sec(double s) { return core::fixedDecimals(s, 3); }

double rangeEnd(const AlignInput& input) {
  const double audioSec = input.signal ? input.signal->durationSec() : 0.0;
  return input.rangeEndSec < 0 ? audioSec : std::min(input.rangeEndSec, audioSec);
}

std::string wordName(const AlignInput& input, std::size_t i) {
  return "word " + std::to_string(i + 1) + " '" + input.words[i].text + "'";
}

// Words spread over [startSec, endSec] in proportion to their phoneme counts: the fallback for
// a span no aligner can place, so the chart stays complete and ordered.
std::vector<core::TimedWord> spread(const AlignInput& input, std::size_t first, std::size_t last,
                                    double startSec, double endSec) {
  std::vector<double> weight;
  double total = 0.0;
  for (std::size_t i = first; i < last; ++i) {
    const double w = i < input.pronunciations.size()
                         ? std::max<double>(1.0, double(input.pronunciations[i].slots.size()))
                         : 1.0;
    weight.push_back(w);
    total += w;
  }
  std::vector<core::TimedWord> out;
  double t = startSec;
  for (std::size_t i = first; i < last; ++i) {
    core::TimedWord w;
    w.text = input.words[i].text;
    w.startSec = t;
    t += (endSec - startSec) * weight[i - first] / total;
    w.endSec = i + 1 == last ? endSec : t;
    w.confidence = kSpreadConfidence;
    w.source = core::TimingSource::Fallback;
    out.push_back(std::move(w));
  }
  return out;
}

AlignInput subInput(const AlignInput& input, std::size_t first, std::size_t last, double startSec,
                    double endSec) {
  AlignInput sub;
  sub.signal = input.signal;
  sub.words.assign(input.words.begin() + long(first), input.words.begin() + long(last));
  if (input.pronunciations.size() >= last) {
    sub.pronunciations.assign(input.pronunciations.begin() + long(first),
                              input.pronunciations.begin() + long(last));
  }
  sub.sourceName = input.sourceName;
  sub.rangeStartSec = startSec;
  sub.rangeEndSec = endSec;
  sub.betweenLocks = true;
  return sub;
}

}  // namespace

void validateLocks(const AlignInput& input) {
  const double lo = input.rangeStartSec;
  const double hi = rangeEnd(input);
  std::vector<WordLock> locks = input.locks;
  std::sort(locks.begin(), locks.end(),
            [](const WordLock& a, const WordLock& b) { return a.wordIndex < b.wordIndex; });
  const std::string where = "align: " + input.sourceName + ": locked ";
  for (std::size_t k = 0; k < locks.size(); ++k) {
    const WordLock& l = locks[k];
    if (l.wordIndex >= input.words.size()) {
      throw InputError(where + "word index " + std::to_string(l.wordIndex + 1) +
                       " is past the script's " + std::to_string(input.words.size()) + " words");
    }
    const std::string name = wordName(input, l.wordIndex);
    if (k > 0 && locks[k - 1].wordIndex == l.wordIndex) {
      throw InputError(where + name + " is locked twice");
    }
    if (!(l.endSec >= l.startSec) || !std::isfinite(l.startSec) || !std::isfinite(l.endSec)) {
      throw InputError(where + name + " ends at " + sec(l.endSec) + " s, before its start " +
                       sec(l.startSec) + " s");
    }
    if (l.startSec < lo - kTouchToleranceSec || l.endSec > hi + kTouchToleranceSec) {
      throw InputError(where + name + " (" + sec(l.startSec) + "-" + sec(l.endSec) +
                       " s) is outside the audio (" + sec(lo) + "-" + sec(hi) +
                       " s); fix its times in the corrections file");
    }
    if (k > 0 && l.startSec < locks[k - 1].endSec - kTouchToleranceSec) {
      throw InputError(where + name + " starts at " + sec(l.startSec) + " s, before " +
                       wordName(input, locks[k - 1].wordIndex) + " ends (" +
                       sec(locks[k - 1].endSec) +
                       " s): locked words must keep script order without overlapping");
    }
  }
}

ConstrainedResult alignWithLocks(const Aligner& inner, const AlignInput& input) {
  ConstrainedResult result;
  if (input.locks.empty()) {
    result.chart = inner.align(input);
    return result;
  }
  validateLocks(input);
  std::vector<WordLock> locks = input.locks;
  std::sort(locks.begin(), locks.end(),
            [](const WordLock& a, const WordLock& b) { return a.wordIndex < b.wordIndex; });
  const double hi = rangeEnd(input);

  auto& words = result.chart.words;
  auto& phones = result.chart.phones;
  auto alignSpan = [&](std::size_t first, std::size_t last, double startSec, double endSec, bool lockBefore,
                       bool lockAfter) {
    if (first >= last) return;
    const std::size_t n = last - first;
    startSec = std::max(startSec, input.rangeStartSec);
    endSec = std::max(endSec, startSec);
    const std::string what = std::to_string(n) + (n == 1 ? " word" : " words") + " between " +
                             sec(startSec) + " and " + sec(endSec) + " s ('" +
                             input.words[first].text + (n > 1 ? "'..'" + input.words[last - 1].text : "") + "')";
    if (endSec - startSec < kMinSpanSecPerWord * double(n)) {
      result.diagnostics.push_back(what + ": too little time between locked words; spread by "
                                          "phoneme count, check the corrections there");
      for (auto& w : spread(input, first, last, startSec, endSec)) words.push_back(std::move(w));
      return;
    }
    core::TimingChart part;
    try {
      part = inner.align(subInput(input, first, last, startSec, endSec));
      if (part.words.size() != n) {
        throw Error("aligner " + inner.name() + " returned " + std::to_string(part.words.size()) +
                    " words for " + std::to_string(n));
      }
    } catch (const InputError& e) {
      result.diagnostics.push_back(what + ": " + inner.name() + " aligner failed (" + e.what() +
                                   "); spread by phoneme count");
      for (auto& w : spread(input, first, last, startSec, endSec)) words.push_back(std::move(w));
      return;
    }
    // Keep the span's words inside it and in order even if the inner aligner strays.
    double floor = startSec;
    for (auto& w : part.words) {
      w.startSec = std::clamp(w.startSec, floor, endSec);
      w.endSec = std::clamp(w.endSec, w.startSec, endSec);
      floor = w.endSec;
    }
    const double firstStart = part.words.front().startSec, lastEnd = part.words.back().endSec;
    const bool snapStart = lockBefore && firstStart > startSec && firstStart - startSec < kLockSnapSec &&
                           part.words.front().endSec > startSec;
    const bool snapEnd = lockAfter && lastEnd < endSec && endSec - lastEnd < kLockSnapSec &&
                         part.words.back().startSec < endSec;
    if (snapStart) part.words.front().startSec = startSec;
    if (snapEnd) part.words.back().endSec = endSec;
    for (auto& w : part.words) words.push_back(std::move(w));
    for (auto& p : part.phones) {
      p.startSec = std::clamp(p.startSec, startSec, endSec);
      p.endSec = std::clamp(p.endSec, p.startSec, endSec);
      if (snapStart && p.wordIndex == 0 && p.startSec == firstStart) p.startSec = startSec;
      if (snapEnd && p.wordIndex == int(n) - 1 && p.endSec == lastEnd) p.endSec = endSec;
      if (p.wordIndex >= 0) p.wordIndex += int(first);
      phones.push_back(std::move(p));
    }
  };

  // Phone boundaries inside locked words: the inner aligner runs once per run of consecutive
  // locked words, on exactly their range, and each word's phones are mapped linearly from where
  // the inner aligner put the word onto the word's locked times. One call per run, not per word:
  // a long take with most words kept costs a few calls, not hundreds.
  auto lockedPhones = [&](std::size_t k0, std::size_t k1) {  // locks[k0..k1)
    const WordLock& a = locks[k0];
    const WordLock& b = locks[k1 - 1];
    if (b.endSec - a.startSec < kMinSpanSecPerWord * double(k1 - k0)) return;
    core::TimingChart run;
    try {
      run = inner.align(subInput(input, a.wordIndex, b.wordIndex + 1, a.startSec, b.endSec));
    } catch (const InputError&) {
      return;  // no phones for these words: the keyframe engine divides them by their phonemes
    }
    if (run.words.size() != k1 - k0) return;
    for (auto p : run.phones) {
      if (p.wordIndex < 0 || std::size_t(p.wordIndex) >= k1 - k0) continue;
      const auto& from = run.words[std::size_t(p.wordIndex)];
      const WordLock& to = locks[k0 + std::size_t(p.wordIndex)];
      if (!(from.endSec > from.startSec)) continue;
      const double scale = (to.endSec - to.startSec) / (from.endSec - from.startSec);
      auto map = [&](double t) {
        return std::clamp(to.startSec + (t - from.startSec) * scale, to.startSec, to.endSec);
      };
      p.startSec = map(p.startSec);
      p.endSec = std::max(p.startSec, map(p.endSec));
      p.wordIndex = int(to.wordIndex);
      phones.push_back(std::move(p));
    }
  };

  std::size_t next = 0;
  double cursor = input.rangeStartSec;
  for (std::size_t k = 0; k < locks.size(); ++k) {
    const WordLock& l = locks[k];
    alignSpan(next, l.wordIndex, cursor, l.startSec, k > 0, true);
    // Start of a run of consecutive locked words: its phones in one call.
    if (k == 0 || locks[k - 1].wordIndex + 1 != l.wordIndex) {
      std::size_t end = k + 1;
      while (end < locks.size() && locks[end].wordIndex == locks[end - 1].wordIndex + 1) ++end;
      lockedPhones(k, end);
    }
    core::TimedWord w;
    w.text = input.words[l.wordIndex].text;
    w.startSec = l.startSec;
    w.endSec = l.endSec;
    w.confidence = 1.0;
    w.source = core::TimingSource::Locked;
    words.push_back(std::move(w));
    next = l.wordIndex + 1;
    cursor = std::max(cursor, l.endSec);
  }
  alignSpan(next, input.words.size(), cursor, hi, !locks.empty(), false);
  std::stable_sort(phones.begin(), phones.end(), [](const core::TimedPhone& a, const core::TimedPhone& b) {
    return a.startSec < b.startSec;
  });
  return result;
}

ConstrainedAligner::ConstrainedAligner(std::shared_ptr<const Aligner> inner)
    : inner_(std::move(inner)) {
  if (!inner_) throw InvalidArgument("align: ConstrainedAligner needs an inner aligner");
}

std::string ConstrainedAligner::name() const { return inner_->name(); }

core::TimingChart ConstrainedAligner::align(const AlignInput& input) const {
  return alignWithLocks(*inner_, input).chart;
}

}  // namespace speaku2::align
