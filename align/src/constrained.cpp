#include "speaku2/align/constrained.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "speaku2/core/error.hpp"
#include "speaku2/core/phoneme.hpp"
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

namespace {

// The ARPAbet labels a pronunciation gives its phones (holds have none).
std::vector<std::string> labelsOf(const std::vector<core::PhonemeSlot>& slots) {
  std::vector<std::string> out;
  for (const auto& s : slots) {
    if (!s.hold) out.emplace_back(core::toArpabet(s.phoneme));
  }
  return out;
}

// The pronunciation a locked word keeps: the variant of `pron` whose phones are `phones`'
// labels (so holds survive), else one made of the labels themselves; no other variants.
core::Pronunciation pinned(const core::Pronunciation& pron, const std::vector<PhoneLock>& phones) {
  std::vector<std::string> want;
  for (const auto& p : phones) want.push_back(p.phone);
  core::Pronunciation out;
  out.source = pron.source;
  if (labelsOf(pron.slots) == want) {
    out.slots = pron.slots;
    return out;
  }
  for (const auto& v : pron.variants) {
    if (labelsOf(v) == want) {
      out.slots = v;
      return out;
    }
  }
  for (const auto& label : want) {
    const auto ph = core::phonemeFromArpabet(label);
    if (!ph) return pron;  // not ARPAbet: the aligner cannot use it; it still gets the labels
    out.slots.push_back({*ph, false});
  }
  return out;
}

// Every phone time locked, but for the first phone's start and the last one's end, which then
// are the word's: the word's phones need no alignment.
bool allPhonesLocked(const WordLock& l) {
  if (!l.phones) return false;
  const auto& ps = *l.phones;
  for (std::size_t k = 0; k < ps.size(); ++k) {
    if ((!ps[k].startSec && k > 0) || (!ps[k].endSec && k + 1 < ps.size())) return false;
  }
  return true;
}

// The phones of locked word `l` (script word l.wordIndex), given where an alignment put its
// phones (`aligned`, in order; empty or of another count: spread evenly instead). Locked times
// exact; the others mapped piecewise linearly between the locked times (and the word's edges)
// around them.
std::vector<core::TimedPhone> lockedWordPhones(const WordLock& l, std::vector<core::TimedPhone> aligned) {
  const auto& want = *l.phones;
  const std::size_t m = want.size();
  std::vector<core::TimedPhone> out;
  if (m == 0) return out;
  if (aligned.size() != m) {
    aligned.clear();
    for (std::size_t k = 0; k < m; ++k) {
      core::TimedPhone p;
      p.startSec = l.startSec + (l.endSec - l.startSec) * double(k) / double(m);
      p.endSec = l.startSec + (l.endSec - l.startSec) * double(k + 1) / double(m);
      aligned.push_back(p);
    }
  }
  // Slots in time order: start of phone 0, end of phone 0, start of phone 1, ...
  const std::size_t slots = 2 * m;
  std::vector<double> from(slots);
  std::vector<std::optional<double>> to(slots);
  for (std::size_t k = 0; k < m; ++k) {
    from[2 * k] = aligned[k].startSec;
    from[2 * k + 1] = aligned[k].endSec;
    to[2 * k] = want[k].startSec;
    to[2 * k + 1] = want[k].endSec;
  }
  // The word's edges anchor the first and last phone when they are not locked.
  const double alignedStart = std::min(from.front(), l.startSec);
  const double alignedEnd = std::max(from.back(), l.endSec);
  std::vector<double> at(slots);
  std::size_t a = slots;  // the last anchor, slots: the word's start
  for (std::size_t s = 0; s <= slots; ++s) {
    if (s < slots && !to[s]) continue;
    const double ta = a == slots ? l.startSec : *to[a];
    const double fa = a == slots ? alignedStart : from[a];
    const double tb = s == slots ? l.endSec : *to[s];
    const double fb = s == slots ? alignedEnd : from[s];
    const std::size_t lo = a == slots ? 0 : a + 1;
    for (std::size_t k = lo; k < s; ++k) {
      // Where the alignment collapsed the stretch, place its times evenly by slot.
      const double f = fb > fa ? (from[k] - fa) / (fb - fa) : double(k + 1 - lo) / double(s + 1 - lo);
      at[k] = ta + std::clamp(f, 0.0, 1.0) * (tb - ta);
    }
    if (s < slots) at[s] = *to[s];
    a = s;
  }
  double floor = l.startSec;
  for (std::size_t k = 0; k < m; ++k) {
    core::TimedPhone p;
    p.phone = want[k].phone;
    p.startSec = want[k].startSec ? at[2 * k] : std::clamp(at[2 * k], floor, l.endSec);
    p.endSec = want[k].endSec ? at[2 * k + 1] : std::clamp(at[2 * k + 1], p.startSec, l.endSec);
    p.wordIndex = int(l.wordIndex);
    p.confidence = aligned[k].confidence;
    floor = p.endSec;
    out.push_back(std::move(p));
  }
  return out;
}

// Closes the gaps `input.joinedAfter` asks to close inside an aligned span (words and phones at
// absolute word indices): a gap between two aligned words closes at its middle.
void joinAlignedWords(const AlignInput& input, std::size_t first, std::vector<core::TimedWord>& words,
                      std::vector<core::TimedPhone>& phones) {
  for (const std::size_t i : input.joinedAfter) {
    if (i < first || i + 1 >= first + words.size()) continue;
    auto& a = words[i - first];
    auto& b = words[i + 1 - first];
    if (!(b.startSec > a.endSec)) continue;
    const double mid = (a.endSec + b.startSec) / 2;
    for (auto& p : phones) {
      if (p.wordIndex == int(i) && p.endSec == a.endSec) p.endSec = mid;
      if (p.wordIndex == int(i + 1) && p.startSec == b.startSec) p.startSec = mid;
    }
    a.endSec = mid;
    b.startSec = mid;
  }
}

bool joined(const AlignInput& input, std::size_t i) {
  return std::find(input.joinedAfter.begin(), input.joinedAfter.end(), i) != input.joinedAfter.end();
}

/// One span between locks (or a lock and an end of the range): words [first, last) aligned by
/// `inner` between startSec and endSec and appended to `result` (words and phones), kept inside
/// the span and in order, joined to a lock they touched before (AlignInput::joinedAfter); where
/// there is too little time or the inner aligner fails, spread by phoneme count with a note.
/// lockBefore / lockAfter: a locked word ends where the span starts / starts where it ends.
void alignSpan(const Aligner& inner, const AlignInput& input, ConstrainedResult& result, std::size_t first,
               std::size_t last, double startSec, double endSec, bool lockBefore, bool lockAfter) {
  auto& words = result.chart.words;
  auto& phones = result.chart.phones;
  if (first >= last) return;
  const std::size_t n = last - first;
  startSec = std::max(startSec, input.rangeStartSec);
  endSec = std::max(endSec, startSec);
  const std::string what = std::to_string(n) + (n == 1 ? " word" : " words") + " between " +
                           sec(startSec) + " and " + sec(endSec) + " s ('" +
                           input.words[first].text + (n > 1 ? "'..'" + input.words[last - 1].text : "") + "')";
  const auto spreadWith = [&](const std::string& reason) {
    result.diagnostics.push_back(what + ": " + reason);
    result.notes.push_back({first, last, reason});
    for (auto& w : spread(input, first, last, startSec, endSec)) words.push_back(std::move(w));
  };
  if (endSec - startSec < kMinSpanSecPerWord * double(n)) {
    spreadWith("too little time between locked words; spread by phoneme count, check the corrections there");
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
    spreadWith(inner.name() + " aligner failed (" + e.what() + "); spread by phoneme count");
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
  // Next to a lock the span's first word starts at the lock's end when it touched it before
  // (joinedAfter), or when the decoder's first-frame offset left a sliver (kLockSnapSec).
  const bool joinStart = lockBefore && first > 0 && joined(input, first - 1);
  const bool joinEnd = lockAfter && joined(input, last - 1);
  const bool snapStart = lockBefore && firstStart > startSec &&
                         (joinStart || (firstStart - startSec < kLockSnapSec && part.words.front().endSec > startSec));
  const bool snapEnd = lockAfter && lastEnd < endSec &&
                       (joinEnd || (endSec - lastEnd < kLockSnapSec && part.words.back().startSec < endSec));
  if (snapStart) part.words.front().startSec = startSec;
  if (snapEnd) part.words.back().endSec = endSec;
  std::vector<core::TimedPhone> spanPhones;
  for (auto& p : part.phones) {
    p.startSec = std::clamp(p.startSec, startSec, endSec);
    p.endSec = std::clamp(p.endSec, p.startSec, endSec);
    if (snapStart && p.wordIndex == 0 && p.startSec == firstStart) p.startSec = startSec;
    if (snapEnd && p.wordIndex == int(n) - 1 && p.endSec == lastEnd) p.endSec = endSec;
    if (p.wordIndex >= 0) p.wordIndex += int(first);
    spanPhones.push_back(std::move(p));
  }
  joinAlignedWords(input, first, part.words, spanPhones);
  // Words the inner aligner placed with its own fallback (the acoustic aligner's energy
  // segmenter where its decoder matched nothing): the review says where and why.
  for (std::size_t k = 0; k < n;) {
    if (part.words[k].source != core::TimingSource::Fallback) {
      ++k;
      continue;
    }
    std::size_t e = k;
    while (e < n && part.words[e].source == core::TimingSource::Fallback) ++e;
    const std::string reason = "the " + inner.name() + " aligner could not match " +
                               (e - k == 1 ? std::string("this word") : "these " + std::to_string(e - k) + " words") +
                               " to the recording between " + sec(part.words[k].startSec) + " and " +
                               sec(part.words[e - 1].endSec) +
                               " s; placed by the energy segmenter, check both boundaries";
    result.diagnostics.push_back(what + ": " + reason);
    result.notes.push_back({first + k, first + e, reason});
    k = e;
  }
  for (auto& w : part.words) words.push_back(std::move(w));
  for (auto& p : spanPhones) phones.push_back(std::move(p));
}

// Phone boundaries inside locked words. A lock whose phones are all locked gets them as they
// are: no alignment, so a kept word's phones come back exactly. The others: the inner aligner
// runs once per run of consecutive such locks, on exactly their range (a locked word keeps its
// pronunciation: the aligner is given only that), and each word's phones are mapped from where
// the inner aligner put them onto the word's locked times. One call per run, not per word: a
// long take with most words kept costs a few calls, not hundreds.
// This appends to `phones` those of locks[k0..k1), consecutive locked words none of which has
// all its phones locked.
void alignLockedPhones(const Aligner& inner, const AlignInput& input, const std::vector<WordLock>& locks,
                       std::size_t k0, std::size_t k1, std::vector<core::TimedPhone>& phones) {
  const WordLock& a = locks[k0];
  const WordLock& b = locks[k1 - 1];
  core::TimingChart run;
  bool aligned = false;
  if (b.endSec - a.startSec >= kMinSpanSecPerWord * double(k1 - k0)) {
    AlignInput sub = subInput(input, a.wordIndex, b.wordIndex + 1, a.startSec, b.endSec);
    for (std::size_t k = k0; k < k1; ++k) {
      const std::size_t local = locks[k].wordIndex - a.wordIndex;
      if (locks[k].phones && local < sub.pronunciations.size()) {
        sub.pronunciations[local] = pinned(sub.pronunciations[local], *locks[k].phones);
      }
    }
    try {
      run = inner.align(sub);
      aligned = run.words.size() == k1 - k0;
    } catch (const InputError&) {
      // no phones from the aligner for these words: locked ones keep theirs, the rest are
      // spread evenly, and words without locked phones get none (the keyframe engine
      // divides them by their phonemes)
    }
  }
  for (std::size_t k = k0; k < k1; ++k) {
    const WordLock& to = locks[k];
    const std::size_t local = k - k0;
    std::vector<core::TimedPhone> its;
    if (aligned) {
      for (const auto& p : run.phones) {
        if (p.wordIndex == int(local)) its.push_back(p);
      }
    }
    if (to.phones) {
      for (auto& p : lockedWordPhones(to, std::move(its))) phones.push_back(std::move(p));
      continue;
    }
    if (!aligned) continue;
    const auto& from = run.words[local];
    if (!(from.endSec > from.startSec)) continue;
    const double scale = (to.endSec - to.startSec) / (from.endSec - from.startSec);
    auto map = [&](double t) {
      return std::clamp(to.startSec + (t - from.startSec) * scale, to.startSec, to.endSec);
    };
    for (auto p : its) {
      p.startSec = map(p.startSec);
      p.endSec = std::max(p.startSec, map(p.endSec));
      p.wordIndex = int(to.wordIndex);
      phones.push_back(std::move(p));
    }
  }
}

}  // namespace

ConstrainedResult alignWithLocks(const Aligner& inner, const AlignInput& input) {
  ConstrainedResult result;
  if (input.locks.empty() && input.joinedAfter.empty()) {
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
  std::size_t next = 0;
  double cursor = input.rangeStartSec;
  for (std::size_t k = 0; k < locks.size(); ++k) {
    const WordLock& l = locks[k];
    alignSpan(inner, input, result, next, l.wordIndex, cursor, l.startSec, k > 0, true);
    if (allPhonesLocked(l)) {
      for (auto& p : lockedWordPhones(l, {})) phones.push_back(std::move(p));
    } else if (k == 0 || locks[k - 1].wordIndex + 1 != l.wordIndex || allPhonesLocked(locks[k - 1])) {
      // Start of a run of consecutive locked words whose phones need aligning: in one call.
      std::size_t end = k + 1;
      while (end < locks.size() && locks[end].wordIndex == locks[end - 1].wordIndex + 1 &&
             !allPhonesLocked(locks[end])) {
        ++end;
      }
      alignLockedPhones(inner, input, locks, k, end, phones);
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
  alignSpan(inner, input, result, next, input.words.size(), cursor, hi, !locks.empty(), false);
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
